"""The plan executed by an arm in 3D: a MuJoCo simulation of every plan (docs/MODEL.md, *Simulation*).

``run(instance, plan, ...)`` simulates a plan and returns its report; ``scene_xml(instance)``
is the MJCF of the world (shelf, objects, obstacles, arm) for users who put their own robot in
the shelf; ``snapshot(...)`` writes one PNG frame; ``python -m msmcts.sim INSTANCE PLAN`` is the
command line. Needs the ``sim`` extra (``pip install "msmcts[sim]"``): MuJoCo, numpy, imageio,
tqdm, and imageio-ffmpeg for MP4. ``scene_xml`` alone needs none of them.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence

from ._run import CAMERAS, DEFAULT_UNIT, INSTALL_HINT, run
from ._world import World, load_json, scene_xml_of

__all__ = ["run", "scene_xml", "snapshot", "INSTALL_HINT"]


def scene_xml(instance, unit: float = DEFAULT_UNIT) -> str:
    """The MJCF (MuJoCo's XML) of ``instance`` with one scene unit = ``unit`` metres.

    Bodies and geoms are named after their part: ``floor``, ``wall:left``, ``wall:right``,
    ``wall:back``, ``ceiling``, ``table``, ``object:<id>`` (a free body, its geom, a cylinder or
    a box, and its free joint), ``obstacle:<id>``, ``arm:...`` (the base post, the yaw hinge, the lift, the
    telescoping sections, the hand, its wrist and fingers), welds ``grasp:<id>``, cameras
    ``front`` and ``top``. Raises ``ValueError`` for a bad instance or ``unit``.
    """
    from .. import render_svg

    import math

    if isinstance(unit, bool) or not isinstance(unit, (int, float)) or not (
        math.isfinite(unit) and unit > 0
    ):
        raise ValueError(f"unit: must be a positive number, got {unit!r}")
    inst = load_json("instance", instance)
    render_svg(inst)  # bad input raises ValueError, as everywhere
    return scene_xml_of(World.from_instance(inst), float(unit))


def snapshot(
    instance,
    plan,
    path,
    *,
    action: int = 0,
    phase: str = "turn",
    size: Sequence[int] = (640, 480),
    camera: str = "front",
    unit: float = DEFAULT_UNIT,
) -> Dict[str, Any]:
    """Simulates ``plan`` up to the end of ``phase`` (``"in"``, ``"grasp"``, ``"lift"``,
    ``"retract"``, ``"turn"``, ``"extend"``, ``"lower"``, ``"release"``, ``"return"``) of
    action ``action`` and writes that frame as a PNG to ``path``; returns the partial report."""
    import os

    from ._run import _import_mujoco

    mujoco = _import_mujoco()
    import imageio.v3 as iio

    holder: Dict[str, Any] = {}
    report = run(
        instance,
        plan,
        unit=unit,
        progress=False,
        stop_after=(int(action), phase),
        _frame=holder,
        size=size,
        camera=camera,
    )
    iio.imwrite(os.fspath(path), holder["frame"])
    del mujoco
    return report
