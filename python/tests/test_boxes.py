"""Movable boxes through Python (docs/MODEL.md, *Movable boxes*): box objects and box actions
round-trip through plan, validate and render_svg, bad input names its field, generate(boxes=K)
is the command line's generate --boxes K.

Every plan here is judged by the package's own validator (the Rust judge behind it).
"""

import copy
import json
import math
import os
import pathlib
import subprocess
import warnings

import pytest

import msmcts

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "shelf-with-boxes.json"

# A box and a can swapping sides: each blocks the other's way to its goal, as in the swap of
# docs/MODEL.md, *File formats*; the box also turns.
BOXED = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {
            "id": "cereal",
            "shape": "box",
            "half_extents": [1.2, 0.5],
            "start": [5.0, 5.0],
            "start_angle": 0.3,
            "goal": [15.0, 15.0],
            "goal_angle": 1.2,
        },
        {"id": "can", "start": [15.0, 5.0], "goal": [5.0, 15.0]},
    ],
}

# By hand: the box waits at (2, 8), turned to 1.5, while the can goes to its goal. Without
# reaches (every turn at the home, where the wrist may set any angle).
BOXED_PLAN = {
    "solved": True,
    "actions": [
        {"object": "cereal", "from": [5.0, 5.0], "from_angle": 0.3, "to": [2.0, 8.0], "to_angle": 1.5},
        {"object": "can", "from": [15.0, 5.0], "to": [5.0, 15.0]},
        {"object": "cereal", "from": [2.0, 8.0], "from_angle": 1.5, "to": [15.0, 15.0], "to_angle": 1.2},
    ],
}


def boxed_with(change):
    inst = copy.deepcopy(BOXED)
    change(inst)
    return inst


def plan_with(change):
    plan = copy.deepcopy(BOXED_PLAN)
    change(plan["actions"])
    return plan


def test_a_hand_made_box_plan_validates_and_renders():
    metrics = msmcts.validate(BOXED, BOXED_PLAN)
    assert metrics["steps"] == 3
    expected = math.dist((5, 5), (2, 8)) + math.dist((15, 5), (5, 15)) + math.dist((2, 8), (15, 15))
    assert metrics["relocation_distance"] == pytest.approx(expected)
    assert metrics["lower_bound_steps"] == 2
    svg = msmcts.render_svg(BOXED, BOXED_PLAN)
    assert "<svg" in svg[:200] and 'class="box"' in svg


def test_the_box_fields_round_trip_through_generate_and_render():
    # A box dict keeps its fields through the core: the generator writes them, render reads them.
    [inst] = msmcts.generate(6, 2, boxes=3)
    boxes = [o for o in inst["objects"] if o.get("shape") == "box"]
    assert len(boxes) == 3
    for o in boxes:
        assert "radius" not in o
        a, b = o["half_extents"]
        assert 0.7 <= a <= 1.3 and 0.4 <= b <= 0.9
        assert 0.0 <= o["start_angle"] < math.pi and 0.0 <= o["goal_angle"] < math.pi
    for o in inst["objects"]:
        if o.get("shape", "disc") == "disc":
            assert not {"half_extents", "start_angle", "goal_angle"} & set(o)
    # The same centres as the instance without boxes.
    [plain] = msmcts.generate(6, 2)
    assert [(o["start"], o["goal"]) for o in inst["objects"]] == [
        (o["start"], o["goal"]) for o in plain["objects"]
    ]
    assert msmcts.lower_bounds(inst)["steps"] >= 0
    svg = msmcts.render_svg(inst)
    assert svg.count('class="box"') == 3 and svg.count('class="box-goal"') == 3


def test_generate_with_boxes_is_seeded_and_checks_its_count():
    assert msmcts.generate(5, 1, count=2, boxes=2) == msmcts.generate(5, 1, count=2, boxes=2)
    assert msmcts.generate(5, 1, boxes=0) == msmcts.generate(5, 1)
    with pytest.raises(ValueError) as e:
        msmcts.generate(4, 0, boxes=5)
    assert str(e.value).startswith("boxes: must be at most the number of objects, got 5"), str(e.value)
    with pytest.raises(ValueError) as e:
        msmcts.generate(4, 0, boxes=-1)
    assert str(e.value).startswith("boxes: must be an integer"), str(e.value)
    with pytest.raises(TypeError) as e:
        msmcts.generate(4, 0, boxes=1.0)
    assert str(e.value).startswith("boxes: expected an int, got float"), str(e.value)
    # Boxes and obstacles together: the obstacles drawn after the boxes, the boxes unchanged.
    both = msmcts.generate(6, 4, boxes=2, obstacles=2)
    [boxed] = msmcts.generate(6, 4, boxes=2)
    assert both[0]["objects"] == boxed["objects"]
    assert len(both[0].get("obstacles", [])) <= 2


def test_generated_box_instances_are_the_command_line_s(tmp_path):
    named = os.environ.get("MSMCTS_BIN")
    candidates = [pathlib.Path(named)] if named else []
    candidates += [REPO / "target" / "release" / "msmcts", REPO / "target" / "debug" / "msmcts"]
    binary = next((p for p in candidates if p.is_file() and os.access(p, os.X_OK)), None)
    if binary is None:
        pytest.skip("no msmcts binary (set MSMCTS_BIN or build target/release/msmcts)")
    subprocess.run(
        [str(binary), "generate", "--objects", "6", "--seed", "2", "--count", "2", "--boxes", "3",
         "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    files = sorted(tmp_path.glob("*.json"))
    assert [f.name for f in files] == ["paper-n6-s2-b3-0.json", "paper-n6-s2-b3-1.json"]
    ours = msmcts.generate(6, 2, count=2, boxes=3)
    for f, inst in zip(files, ours):
        assert json.loads(f.read_text()) == inst


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda i: i["objects"][0].update(half_extents=[0.0, 0.5]),
            "objects[0].half_extents[0]: must be positive, got 0",
        ),
        (
            lambda i: i["objects"][0].update(half_extents=[1.2, -0.5]),
            "objects[0].half_extents[1]: must be positive, got -0.5",
        ),
        (lambda i: i["objects"][0].pop("half_extents"), "objects[0].half_extents: missing"),
        (
            lambda i: i["objects"][0].update(start_angle=float("nan")),
            "objects[0].start_angle: must be a finite number",
        ),
        (
            lambda i: i["objects"][0].update(goal_angle=float("inf")),
            "objects[0].goal_angle: must be a finite number",
        ),
        (lambda i: i["objects"][0].update(radius=1.0), "objects[0].radius: "),
        (
            lambda i: i["objects"][1].update(half_extents=[1.0, 1.0]),
            "objects[1].half_extents: not a field of a disc",
        ),
        (
            lambda i: i["objects"][1].update(start_angle=0.5),
            "objects[1].start_angle: not a field of a disc",
        ),
        (
            lambda i: i["objects"][1].update(goal_angle=0.5),
            "objects[1].goal_angle: not a field of a disc",
        ),
        (lambda i: i["objects"][0].update(shape="cylinder"), 'objects[0].shape: unknown shape "cylinder"'),
        # The box at its start turned into the can: overlaps it (named at the later object).
        (
            lambda i: i["objects"][0].update(start=[13.0, 5.0], start_angle=0.0),
            'objects[1].start: overlaps the start of objects[0] ("cereal")',
        ),
        # The box at its goal reaches past the right side of the floor.
        (lambda i: i["objects"][0].update(goal=[19.0, 15.0], goal_angle=0.0), "objects[0].goal: "),
        # ... and past the back at its start, standing up.
        (lambda i: i["objects"][0].update(start=[5.0, 19.0], start_angle=1.5707963), "objects[0].start: "),
        # The can on the box's goal.
        (lambda i: i["objects"][1].update(goal=[15.0, 16.2]), "objects[1].goal: "),
    ],
)
def test_bad_box_instances_raise_value_error_naming_the_field(change, message):
    inst = boxed_with(change)
    for call in [
        lambda: msmcts.plan(inst, iterations=10),
        lambda: msmcts.validate(inst, BOXED_PLAN),
        lambda: msmcts.lower_bounds(inst),
        lambda: msmcts.render_svg(inst),
    ]:
        with pytest.raises(ValueError) as e:
            call()
        assert not isinstance(e.value, msmcts.InvalidPlan)
        assert str(e.value).startswith(message), str(e.value)


def test_a_box_overlapping_an_obstacle_names_both():
    inst = boxed_with(
        lambda i: i.update(
            obstacles=[{"id": "post", "shape": "disc", "center": [6.4, 5.4], "radius": 0.5}]
        )
    )
    with pytest.raises(ValueError) as e:
        msmcts.validate(inst, BOXED_PLAN)
    assert str(e.value).startswith(
        'obstacles[0].center: the disc overlaps the start of objects[0] ("cereal")'
    ), str(e.value)
    # Beside the box's long side, inside its circumscribed disc (1.05 from its centre, the
    # circumradius 1.3) but 0.05 clear of the box itself: a valid instance.
    clear = boxed_with(
        lambda i: i.update(
            obstacles=[{"id": "post", "shape": "disc", "center": [4.69, 6.0], "radius": 0.5}]
        )
    )
    assert "post" in msmcts.render_svg(clear)
    assert msmcts.lower_bounds(clear)["steps"] == 2


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: a[1].update(from_angle=0.0), "actions[1].from_angle: "),
        (lambda a: a[1].update(to_angle=0.0), "actions[1].to_angle: "),
        (lambda a: a[0].pop("to_angle"), 'actions[0].to_angle: missing field (an action of box "cereal"'),
        (lambda a: a[2].pop("from_angle"), 'actions[2].from_angle: missing field (an action of box "cereal"'),
        (lambda a: a[0].update(to_angle=float("nan")), "actions[0].to_angle: must be a finite number"),
    ],
)
def test_bad_box_actions_raise_value_error_naming_the_field(change, message):
    plan = plan_with(change)
    for call in [lambda: msmcts.validate(BOXED, plan), lambda: msmcts.render_svg(BOXED, plan)]:
        with pytest.raises(ValueError) as e:
            call()
        assert not isinstance(e.value, msmcts.InvalidPlan), str(e.value)
        assert str(e.value).startswith(message), str(e.value)


@pytest.mark.parametrize(
    "change, step, rule",
    [
        # Not the box's angle: rule 1.
        (lambda a: a[0].update(from_angle=0.9), 0, "from"),
        # Left at 1.5 at its goal: not at its goal pose.
        (lambda a: a[2].update(to_angle=1.5), 3, "goal"),
        # Turned at a reach inside the shelf without keeping its angle to the arm.
        (lambda a: a[0].update(retrieval_reach=3.0), 0, "grasp-angle"),
    ],
)
def test_box_plans_that_break_a_rule_raise_invalid_plan(change, step, rule):
    plan = plan_with(change)
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(BOXED, plan)
    assert (e.value.step, e.value.rule) == (step, rule), e.value.message


def test_a_box_angle_within_the_tolerance_or_a_half_turn_away_is_the_same():
    def turned(a):
        a[0]["from_angle"] = 0.3 + math.pi
        a[2]["to_angle"] = 1.2 + 5e-5 - 2 * math.pi

    assert msmcts.validate(BOXED, plan_with(turned))["steps"] == 3


def test_a_box_scene_is_planned_and_its_plan_validated():
    plan = msmcts.plan(BOXED, seed=0, iterations=5000, time_limit=None)
    assert plan["solved"] is True, plan.get("reason")
    metrics = msmcts.validate(BOXED, plan)
    assert metrics["steps"] == len(plan["actions"]) >= 2
    for a in plan["actions"]:
        if a["object"] == "cereal":
            assert {"from_angle", "to_angle"} <= set(a)
        else:
            assert not {"from_angle", "to_angle"} & set(a)
    last = [a for a in plan["actions"] if a["object"] == "cereal"][-1]
    assert last["to_angle"] == pytest.approx(1.2, abs=1e-4)
    # The same seed and budget give the same plan.
    again = msmcts.plan(BOXED, seed=0, iterations=5000, time_limit=None)
    assert again["actions"] == plan["actions"]


def test_the_example_shelf_with_boxes_plans_and_validates():
    instance = json.loads(EXAMPLE.read_text())
    shapes = [o.get("shape", "disc") for o in instance["objects"]]
    assert "box" in shapes and "disc" in shapes
    msmcts.render_svg(instance)  # a valid instance
    plan = msmcts.plan(EXAMPLE, seed=0, iterations=20000, time_limit=None)
    assert plan["solved"] is True, plan.get("reason")
    assert msmcts.validate(EXAMPLE, plan)["steps"] == len(plan["actions"])
    assert "<svg" in msmcts.render_svg(EXAMPLE, plan)[:200]


def test_generate_warns_when_a_box_stays_a_disc():
    # 1,000 draws per box; in a crowded instance some objects find no valid box pose. Whether one
    # does is the generator's; here only that a kept disc is said, never silently dropped.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = msmcts.generate(8, 0, count=4, boxes=8)
    kept = [str(w.message) for w in caught if "stayed discs" in str(w.message)]
    for inst, name in zip(out, [f"paper-n8-s0-b8-{i}" for i in range(4)]):
        boxes = sum(o.get("shape") == "box" for o in inst["objects"])
        said = [m for m in kept if m.startswith(name + ":")]
        assert (boxes < 8) == bool(said), (name, boxes, said)


def test_box_fields_read_the_same_from_dicts_and_files_and_file_errors_name_the_path(tmp_path):
    inst_path = tmp_path / "boxed.json"
    plan_path = tmp_path / "plan.json"
    inst_path.write_text(json.dumps(BOXED))
    plan_path.write_text(json.dumps(BOXED_PLAN))
    assert msmcts.validate(inst_path, plan_path) == msmcts.validate(BOXED, BOXED_PLAN)
    assert msmcts.render_svg(str(inst_path), str(plan_path)) == msmcts.render_svg(BOXED, BOXED_PLAN)
    bad = plan_with(lambda a: a[0].pop("to_angle"))
    plan_path.write_text(json.dumps(bad))
    with pytest.raises(ValueError) as e:
        msmcts.validate(inst_path, plan_path)
    assert str(e.value).startswith(f"{plan_path}: actions[0].to_angle: missing field"), str(e.value)
    inst_path.write_text(json.dumps(boxed_with(lambda i: i["objects"][0].update(shape="cone"))))
    with pytest.raises(ValueError) as e:
        msmcts.lower_bounds(inst_path)
    assert str(e.value).startswith(f'{inst_path}: objects[0].shape: unknown shape "cone"'), str(e.value)


@pytest.mark.parametrize("baseline", ["birrt-mrs", "perts-cirs"])
def test_the_baselines_refuse_a_scene_with_boxes_with_value_error(baseline):
    # As on the command line (exit 2): a planner that cannot plan boxes is bad input for the
    # scene, not a plan that failed.
    with pytest.raises(ValueError, match=f"planner: {baseline}"):
        msmcts.plan(EXAMPLE, planner=baseline, iterations=100, time_limit=None)
