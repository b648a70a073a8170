"""Tests of msmcts.sim, the MuJoCo simulation of plans (docs/MODEL.md, *Simulation*).

They need the ``sim`` extra (``pip install "./python[sim]"``) and are skipped, with the reason
printed by ``pytest -rs``, without it. The video tests also need an offscreen OpenGL context
(``MUJOCO_GL=egl`` or ``osmesa`` on a headless machine) and are skipped with the reason when
none can be made.
"""

import copy
import json
import os
import pathlib
import subprocess
import sys

import pytest

import msmcts

mujoco = pytest.importorskip("mujoco", reason='the sim extra is not installed: pip install "./python[sim]"')
sim = pytest.importorskip("msmcts.sim")

SWAP = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
        {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9},
    ],
}

# One object from the far left to the far right of the shelf, and a neighbour n by the left
# wall, at its goal but in a's way out (it must wait in a buffer; there is room for one clear
# of the walls). Every start and goal tunnel clears the walls, but a turn at a's full reach
# (21.19) sweeps the back wall (at 90 degrees the carried disc's front would be at
# y = -2 + 22.19 = 20.19 > 20). Planned with check_walls, the turn is held back.
CORNERS = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "a", "start": [3.0, 18.0], "goal": [17.0, 18.0]},
        {"id": "n", "start": [3.2, 12.0], "goal": [3.2, 12.0]},
    ],
}


def hard_instance():
    """An 8-object instance of the paper's suite (hard level, as the authors' hard instances:
    8 objects on the 20 x 20 floor) whose plan needs buffers."""
    return msmcts.generate(8, 0, count=2)[1]


def quick(report):
    """The facts a failed assertion should show."""
    return json.dumps(
        {k: v for k, v in report.items() if k != "actions"}
        | {"bad": [a for a in report["actions"] if a["collisions"] or a["disturbed"] or a["grasp_missed"]]},
        indent=1,
    )[:4000]


def test_import_msmcts_never_imports_mujoco():
    code = "import sys, msmcts; msmcts.planners(); print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_scene_xml_names_every_part_and_loads():
    inst = copy.deepcopy(SWAP)
    inst["obstacles"] = [
        {"id": "post", "shape": "disc", "center": [10.0, 17.0], "radius": 0.8},
        {"id": "crate", "shape": "box", "center": [17.0, 11.0], "half_extents": [1.0, 0.5], "angle": 0.3},
    ]
    xml = sim.scene_xml(inst)
    m = mujoco.MjModel.from_xml_string(xml)
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom)}
    for n in ["floor", "wall:left", "wall:right", "wall:back", "ceiling", "table", "object:a",
              "object:b", "obstacle:post", "obstacle:crate", "arm:post", "arm:finger_left",
              "arm:finger_right"]:
        assert n in names, n
    bodies = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(m.nbody)}
    assert {"object:a", "object:b", "arm:base", "arm:hand"} <= bodies
    # One scene unit = 0.05 m: object a's disc of radius 1 is 5 cm, its height 3 r = 15 cm.
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object:a")
    assert m.geom_size[g][0] == pytest.approx(0.05)
    assert m.geom_size[g][1] == pytest.approx(0.075)
    # The shelf's ceiling at 5 r = 25 cm, or the instance's own height.
    inst["shelf_height"] = 6.0
    m2 = mujoco.MjModel.from_xml_string(sim.scene_xml(inst, unit=0.1))
    c = mujoco.mj_name2id(m2, mujoco.mjtObj.mjOBJ_GEOM, "ceiling")
    assert m2.geom_pos[c][2] - m2.geom_size[c][2] == pytest.approx(0.6)


def test_a_valid_hard_plan_simulates_collision_free_and_every_object_ends_at_its_goal():
    inst = hard_instance()
    plan = msmcts.plan(inst, seed=0, iterations=20_000, time_limit=None)
    assert plan["solved"] and len(plan["actions"]) >= 9
    report = sim.run(inst, plan, progress=False)
    assert report["collision_free"], quick(report)
    assert all(not a["disturbed"] and not a["grasp_missed"] for a in report["actions"]), quick(report)
    assert report["max_final_error"] <= 0.01, quick(report)
    assert report["ok"] and report["plan_violation"] is None
    assert len(report["actions"]) == len(plan["actions"])
    assert report["sim_time_s"] > 10.0


def test_a_plan_that_sweeps_through_an_object_shows_that_collision_on_that_action():
    # a straight to its goal first: its placing tunnel sweeps through b (place-tunnel).
    plan = {
        "solved": True,
        "actions": [
            {"object": "a", "from": [5.0, 5.0], "to": [15.0, 15.0]},
            {"object": "b", "from": [15.0, 5.0], "to": [5.0, 15.0]},
        ],
    }
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(SWAP, plan)
    assert e.value.rule == "place-tunnel" and e.value.step == 0
    report = sim.run(SWAP, plan, progress=False, full_retrieval=True)
    assert report["plan_violation"]["rule"] == "place-tunnel"
    first = report["actions"][0]
    assert any("object:b" in c["pair"] for c in first["collisions"]), quick(report)
    assert not report["collision_free"] and not report["ok"]
    assert "b" in first["disturbed"]


def test_a_turn_into_the_back_wall_touches_it_unless_walls_are_checked():
    free = msmcts.plan(CORNERS, seed=0, iterations=2_000, time_limit=None)
    walls = msmcts.plan(CORNERS, seed=0, iterations=2_000, time_limit=None, check_walls=True)
    assert free["solved"] and walls["solved"]
    # n blocks a's way out: it waits in a buffer and comes back.
    assert [a["object"] for a in walls["actions"]].count("n") == 2
    reach = lambda p: [a["retrieval_reach"] for a in p["actions"] if a["object"] == "a"][0]  # noqa: E731
    assert reach(walls) < reach(free) - 0.2
    r_free = sim.run(CORNERS, free, progress=False)
    contacts = [c["pair"] for a in r_free["actions"] for c in a["wall_contacts"]]
    assert any("wall:back" in p for p in contacts), quick(r_free)
    # Not checked: a wall contact does not fail the run.
    assert r_free["ok"] and r_free["collision_free"]
    # Checked, the same plan fails; the plan made with walls checked touches none.
    assert not sim.run(CORNERS, free, progress=False, check_walls=True)["ok"]
    r_walls = sim.run(CORNERS, walls, progress=False, check_walls=True)
    assert r_walls["wall_contacts"] == 0 and r_walls["ok"], quick(r_walls)


def test_full_retrieval_turns_at_the_home():
    plan = msmcts.plan(SWAP, seed=0, iterations=2_000, time_limit=None)
    report = sim.run(SWAP, plan, progress=False, full_retrieval=True)
    assert all(a["reach"] == 0.0 for a in report["actions"])
    assert report["ok"], quick(report)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"unit": 0}, "unit"),
        ({"unit": -0.05}, "unit"),
        ({"fps": 0}, "fps"),
        ({"size": (0, 48)}, "size"),
        ({"size": (64,)}, "size"),
        ({"camera": "side"}, "unknown camera"),
        ({"video": "out.avi"}, ".mp4 or .gif"),
    ],
)
def test_bad_arguments_raise_value_error(kwargs, message):
    plan = {"solved": True, "actions": []}
    with pytest.raises(ValueError, match=message):
        sim.run(SWAP, plan, progress=False, **kwargs)


def test_bad_instances_and_unknown_objects_raise_value_error(tmp_path):
    bad = copy.deepcopy(SWAP)
    bad["robot"]["home"] = [10.0, 1.0]
    with pytest.raises(ValueError, match="robot.home"):
        sim.run(bad, {"solved": True, "actions": []}, progress=False)
    with pytest.raises(ValueError, match="zz"):
        sim.run(SWAP, {"solved": True, "actions": [{"object": "zz", "from": [1, 1], "to": [2, 2]}]}, progress=False)
    missing = tmp_path / "nope.json"
    with pytest.raises(ValueError, match="nope.json"):
        sim.run(missing, {"solved": True, "actions": []}, progress=False)
    low = copy.deepcopy(SWAP)
    low["object_height"] = 4.0
    low["shelf_height"] = 3.0
    with pytest.raises(ValueError, match="shelf_height"):
        sim.scene_xml(low)
    with pytest.raises(ValueError, match="unit"):
        sim.scene_xml(SWAP, unit=0)


def _cli(*args, env=None):
    return subprocess.run(
        [sys.executable, "-m", "msmcts.sim", *map(str, args)],
        capture_output=True,
        text=True,
        check=False,
        env=env,
    )


def test_the_command_line_exits_0_1_and_2(tmp_path):
    inst = tmp_path / "swap.json"
    inst.write_text(json.dumps(SWAP))
    good = tmp_path / "plan.json"
    good.write_text(json.dumps(msmcts.plan(SWAP, seed=0, iterations=2_000, time_limit=None)))
    out = tmp_path / "report.json"
    run = _cli(inst, good, "--json", out, "--quiet")
    assert run.returncode == 0, run.stderr
    assert json.loads(out.read_text())["collision_free"] is True
    assert "0 collisions" in run.stdout
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"solved": True, "actions": [{"object": "a", "from": [5, 5], "to": [15, 15]}]}))
    run = _cli(inst, sweep, "--quiet", "--full-retrieval")
    assert run.returncode == 1, run.stderr
    for args, needle in [
        ((inst, good, "--unit", "0"), "unit"),
        ((inst, good, "--fps", "0"), "fps"),
        ((inst, good, "--size", "0x10"), "size"),
        ((inst, good, "--video", tmp_path / "v.webm"), ".mp4 or .gif"),
        ((inst, tmp_path / "missing.json"), "missing.json"),
        ((inst,), "plan"),
    ]:
        run = _cli(*args, "--quiet")
        assert run.returncode == 2, (args, run.stderr)
        assert needle in run.stderr and run.stderr.startswith("error: "), run.stderr
        assert run.stdout == ""


def test_without_the_extra_the_command_line_says_how_to_install_it(tmp_path):
    # A site directory that hides mujoco: `import mujoco` fails as without the extra.
    hide = tmp_path / "hide"
    hide.mkdir()
    (hide / "mujoco.py").write_text("raise ImportError('No module named mujoco')\n")
    env = dict(os.environ, PYTHONPATH=str(hide) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    run = _cli("i.json", "p.json", env=env)
    assert run.returncode == 2
    assert 'pip install "msmcts[sim]"' in run.stderr


_GL = {}


def _renderer_or_skip():
    """Skips (saying why) when no offscreen OpenGL context can be made. Probed in a child
    process: a failing GL back end may abort the process that tries."""
    if "reason" not in _GL:
        probe = (
            "import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
            "r = mujoco.Renderer(m, 48, 64); r.render(); print('ok')"
        )
        run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=False)
        ok = run.returncode == 0 and run.stdout.strip() == "ok"
        tail = (run.stderr.strip().splitlines() or ["no output"])[-1]
        _GL["reason"] = None if ok else (
            f"no offscreen OpenGL context (MUJOCO_GL={os.environ.get('MUJOCO_GL', 'unset')}: {tail}); "
            "set MUJOCO_GL=egl or osmesa and install libegl1 or libosmesa6"
        )
    if _GL["reason"]:
        pytest.skip(_GL["reason"])


ONE = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [{"id": "a", "start": [10.0, 4.0], "goal": [13.0, 5.0]}],
}


def test_a_gif_of_one_action_at_a_small_size(tmp_path):
    _renderer_or_skip()
    import imageio.v3 as iio

    plan = msmcts.plan(ONE, seed=0, iterations=500, time_limit=None)
    assert len(plan["actions"]) == 1
    out = tmp_path / "one.gif"
    report = sim.run(ONE, plan, video=out, fps=5, size=(64, 48), progress=False)
    assert report["ok"]
    frames = iio.imread(out, index=None)
    assert frames.shape[1:3] == (48, 64)
    # One frame per 1/5 s of simulated time (the GIF may merge identical frames: the arm at rest).
    assert abs(report["frames"] - report["sim_time_s"] * 5) <= 1
    assert 2 <= len(frames) <= report["frames"]
    # Frames differ: the arm moves.
    assert (frames[0] != frames[len(frames) // 2]).any()


def test_an_mp4_of_one_action_and_a_png_snapshot(tmp_path):
    _renderer_or_skip()
    pytest.importorskip("imageio_ffmpeg", reason="MP4 needs imageio-ffmpeg")
    import imageio.v3 as iio

    plan = msmcts.plan(ONE, seed=0, iterations=500, time_limit=None)
    out = tmp_path / "one.mp4"
    sim.run(ONE, plan, video=out, fps=5, size=(64, 48), progress=False)
    assert out.stat().st_size > 0
    png = tmp_path / "frame.png"
    sim.snapshot(ONE, plan, png, action=0, phase="turn", size=(64, 48))
    img = iio.imread(png)
    assert img.shape[:2] == (48, 64)


# --- boxes (docs/MODEL.md, *Movable boxes*) -----------------------------------------------------

# A box and a can swapping sides, the box turning on the way (the instance of tests/test_boxes.py).
BOXED = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "cereal", "shape": "box", "half_extents": [1.2, 0.5], "start": [5.0, 5.0],
         "start_angle": 0.3, "goal": [15.0, 15.0], "goal_angle": 1.2},
        {"id": "can", "start": [15.0, 5.0], "goal": [5.0, 15.0]},
    ],
}

# By hand, every turn at the home (no reaches): the wrist sets the box's angle there.
BOXED_PLAN = {
    "solved": True,
    "actions": [
        {"object": "cereal", "from": [5.0, 5.0], "from_angle": 0.3, "to": [2.0, 8.0], "to_angle": 1.5},
        {"object": "can", "from": [15.0, 5.0], "to": [5.0, 15.0]},
        {"object": "cereal", "from": [2.0, 8.0], "from_angle": 1.5, "to": [15.0, 15.0], "to_angle": 1.2},
    ],
}


def test_a_box_is_a_box_geom_at_its_start_pose():
    m = mujoco.MjModel.from_xml_string(sim.scene_xml(BOXED))
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object:cereal")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    # Half extents 1.2 x 0.5 scene units of 5 cm; the object height 3 r_max, r_max the box's
    # half-diagonal hypot(1.2, 0.5) = 1.3 (larger than the can's 1): 19.5 cm, half 9.75 cm.
    assert list(m.geom_size[g]) == pytest.approx([0.06, 0.025, 0.0975])
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object:cereal")
    xm = d.xmat[b]
    assert __import__("math").atan2(xm[3], xm[0]) == pytest.approx(0.3)
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "arm:wrist") >= 0


def test_a_box_plan_simulates_collision_free_and_the_box_ends_at_its_goal_angle():
    assert msmcts.validate(BOXED, BOXED_PLAN)["steps"] == 3
    report = sim.run(BOXED, BOXED_PLAN, progress=False)
    assert report["collision_free"], quick(report)
    assert all(not a["disturbed"] and not a["grasp_missed"] for a in report["actions"]), quick(report)
    assert report["max_final_error"] <= 0.01, quick(report)
    assert set(report["final_angle_errors"]) == {"cereal"}
    assert report["max_final_angle_error"] < 0.01, quick(report)
    assert report["ok"] and report["plan_violation"] is None


def test_a_box_left_at_the_wrong_angle_is_reported():
    # The last placement keeps the buffer's angle 1.5: the judge says goal, the simulation
    # shows the box 0.3 rad off its goal angle.
    plan = copy.deepcopy(BOXED_PLAN)
    plan["actions"][2]["to_angle"] = 1.5
    report = sim.run(BOXED, plan, progress=False)
    assert report["plan_violation"]["rule"] == "goal"
    assert report["max_final_angle_error"] == pytest.approx(0.3, abs=0.01), quick(report)
    assert report["max_final_error"] <= 0.01 and not report["ok"]


def test_inside_the_shelf_the_grasp_is_rigid_and_only_at_the_home_the_wrist_turns():
    import math

    # The box alone to its buffer (the plan stops there: the judge says goal, the simulation
    # still runs it). The arm turns from th_f to th_t.
    th_f = math.atan2(5.0 + 2.0, 5.0 - 10.0)
    th_t = math.atan2(8.0 + 2.0, 2.0 - 10.0)
    kept = 0.3 + th_t - th_f  # the angle a rigid grasp gives the box
    cases = [
        (4.0, kept, kept, "goal"),  # turned at reach 4, keeping its angle to the arm: valid
        (4.0, 1.5, kept, "grasp-angle"),  # the plan asks for 1.5 at reach 4: the grasp stays rigid
        (None, 1.5, 1.5, "goal"),  # at the home the wrist sets 1.5
    ]
    for reach, to_angle, final, rule in cases:
        action = dict(BOXED_PLAN["actions"][0], to_angle=to_angle)
        if reach is not None:
            action["retrieval_reach"] = reach
        report = sim.run(BOXED, {"solved": True, "actions": [action]}, progress=False)
        assert report["plan_violation"]["rule"] == rule, report["plan_violation"]
        assert report["actions"][0]["reach"] == pytest.approx(0.0 if reach is None else reach - 0.05 * math.hypot(1.2, 0.5))
        assert report["collision_free"], quick(report)
        # The error against the goal angle 1.2 tells the final angle (both below 1.2 + pi/2).
        assert report["max_final_angle_error"] == pytest.approx(abs(1.2 - final), abs=0.01), (reach, to_angle, quick(report))


def test_the_planned_shelf_with_boxes_simulates_clean():
    example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "shelf-with-boxes.json"
    plan = msmcts.plan(example, seed=0, iterations=20_000, time_limit=None)
    assert plan["solved"], plan.get("reason")
    report = sim.run(example, plan, progress=False)
    assert report["collision_free"], quick(report)
    assert all(not a["disturbed"] and not a["grasp_missed"] for a in report["actions"]), quick(report)
    assert report["max_final_error"] <= 0.01, quick(report)
    assert report["max_final_angle_error"] < 0.01, quick(report)
    assert report["ok"] and report["plan_violation"] is None
