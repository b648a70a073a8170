"""``python -m msmcts.sim INSTANCE PLAN``: simulate a plan in MuJoCo and report what touched
what (docs/MODEL.md, *Simulation*). Exit 0 when the plan ran clean, 1 when it did not, 2 for bad input
(or without the ``sim`` extra)."""

from __future__ import annotations

import argparse
import json
import os
import sys


def _size(text: str):
    try:
        w, h = text.lower().split("x")
        return (int(w), int(h))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}") from None


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # exit 2 with one line, as the other commands
        sys.stderr.write(f"error: {message}\n")
        sys.exit(2)


def _summary(report) -> str:
    acts = report["actions"]
    col = sum(len(a["collisions"]) for a in acts)
    dist = sum(len(a["disturbed"]) for a in acts)
    miss = sum(a["grasp_missed"] for a in acts)
    return (
        f"{len(acts)} actions: {col} collisions, {report['wall_contacts']} wall contacts"
        f"{' (walls checked)' if report['walls_checked'] else ''}, {dist} disturbed, "
        f"{miss} missed grasps; largest final error {report['max_final_error']:.4f}"
        + (
            f" (angle {report['max_final_angle_error']:.4f} rad)"
            if report.get("final_angle_errors")
            else ""
        )
        + "; "
        f"{report['sim_time_s']:.1f} s simulated in {report['wall_time_s']:.1f} s"
    )


def main(argv=None) -> int:
    p = _Parser(
        prog="python -m msmcts.sim",
        description="Simulate a plan in MuJoCo: an arm executes it in the 3D shelf.",
    )
    p.add_argument("instance", help="the instance file")
    p.add_argument("plan", help="the plan file (msmcts plan's output)")
    p.add_argument("--video", help="write a video (.mp4 needs imageio-ffmpeg, or .gif)")
    p.add_argument("--json", help="write the report here (else a summary on stdout)")
    p.add_argument("--full-retrieval", action="store_true", help="turn every action at the home")
    p.add_argument("--check-walls", action="store_true", help="wall contacts fail the run")
    p.add_argument("--unit", type=float, default=0.05, help="metres per scene unit (0.05)")
    p.add_argument("--fps", type=int, default=30, help="video frames per second (30)")
    p.add_argument("--size", type=_size, default=(640, 480), help="video WIDTHxHEIGHT (640x480)")
    p.add_argument("--camera", default="front", help="front (default) or top")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    if a.video and not os.environ.get("MUJOCO_GL") and not os.environ.get("DISPLAY"):
        # No display: render offscreen with EGL unless told otherwise (docs/MODEL.md,
        # *Simulation*). MuJoCo reads the variable when it is imported.
        os.environ["MUJOCO_GL"] = "egl"
    try:
        import mujoco  # noqa: F401
        import numpy  # noqa: F401
        import imageio  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError as e:
        sys.stderr.write(f'error: the simulation needs the sim extra: pip install "msmcts[sim]" ({e})\n')
        return 2
    from . import run

    try:
        report = run(
            a.instance,
            a.plan,
            unit=a.unit,
            full_retrieval=a.full_retrieval,
            check_walls=True if a.check_walls else None,
            video=a.video,
            fps=a.fps,
            size=a.size,
            camera=a.camera,
            progress=not a.quiet,
        )
    except (ValueError, TypeError) as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    except RuntimeError as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    text = json.dumps(report, indent=2)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            f.write(text + "\n")
        print(_summary(report))
    else:
        print(text)
    if not a.quiet and not a.json:
        sys.stderr.write(_summary(report) + "\n")
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
