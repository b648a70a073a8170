"""Tests of the Python package: real plans checked by the validator, every error path, plans
round-tripped through the command line's JSON, determinism, Ctrl-C and the GIL.

Run with `pytest python/tests` after `pip install ./python`. The command-line tests use the
`msmcts` binary named by the `MSMCTS_BIN` environment variable, else `target/release/msmcts`
of this repository, and are skipped when neither exists.
"""

import ast
import copy
import inspect
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

import msmcts

REPO = pathlib.Path(__file__).resolve().parents[2]

# The instance of the file-format section of docs/MODEL.md: a and b each block the other's way.
SWAP = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
        {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9},
    ],
}

# A valid plan of SWAP, computed by hand: a waits at (2, 8) while b goes to its goal.
SWAP_PLAN = {
    "solved": True,
    "actions": [
        {"object": "a", "from": [5.0, 5.0], "to": [2.0, 8.0]},
        {"object": "b", "from": [15.0, 5.0], "to": [5.0, 15.0]},
        {"object": "a", "from": [2.0, 8.0], "to": [15.0, 15.0]},
    ],
}

# Two goals side by side 2.5 apart: each disc blocks the other's tunnel, so whichever is placed
# last cannot be placed. The goal dependency graph has the cycle a -> b -> a.
CYCLIC = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "a", "start": [3.0, 3.0], "goal": [9.0, 10.0]},
        {"id": "b", "start": [17.0, 3.0], "goal": [11.5, 10.0]},
    ],
}


def hard_instance():
    """An 8-object instance of the paper's suite (hard level) that needs buffers."""
    return msmcts.generate(8, 0, count=2)[1]


def without_time(plan):
    """A plan with its planning time removed (the only part that differs between runs)."""
    plan = copy.deepcopy(plan)
    plan.get("metrics", {}).pop("planning_time_s", None)
    return plan


def write_json(path, value):
    path.write_text(json.dumps(value, indent=2))
    return path


# --- what the package offers ---------------------------------------------------------------


def test_planners_lists_every_name_with_the_default_among_them():
    names = msmcts.planners()
    assert "ms-mcts" in names
    assert msmcts.DEFAULT_PLANNER == "ms-mcts-fvs"
    assert msmcts.DEFAULT_PLANNER in names
    assert len(set(names)) == len(names)


def test_the_stubs_describe_every_public_function_with_its_parameters():
    stub = pathlib.Path(msmcts.__file__).with_name("__init__.pyi")
    assert stub.exists(), "the wheel must ship the type stubs"
    assert pathlib.Path(msmcts.__file__).with_name("py.typed").exists()
    tree = ast.parse(stub.read_text())
    stubbed = {
        node.name: [a.arg for a in node.args.args]
        for node in tree.body
        if isinstance(node, ast.FunctionDef)
    }
    for name in ["plan", "validate", "lower_bounds", "generate", "render_svg", "planners"]:
        runtime = list(inspect.signature(getattr(msmcts, name)).parameters)
        assert stubbed[name] == runtime, name
        assert getattr(msmcts, name).__doc__, name
    assert issubclass(msmcts.InvalidPlan, ValueError)
    assert set(msmcts.__all__) >= {"plan", "validate", "InvalidPlan", "render_svg"}


# --- real plans, checked by the validator ----------------------------------------------------


def test_a_plan_of_the_swap_is_valid_and_meets_the_tight_bound():
    plan = msmcts.plan(SWAP, seed=7, iterations=20_000)
    assert plan["solved"] is True
    assert plan["planner"] == "ms-mcts-fvs"
    metrics = msmcts.validate(SWAP, plan)
    # Each object blocks the other: one must wait in a buffer, 3 steps at least.
    assert metrics["lower_bound_steps"] == 2
    assert metrics["lower_bound_steps_tight"] == 3
    assert metrics["steps"] == len(plan["actions"]) == 3
    assert "planning_time_s" not in metrics
    for key in ["steps", "relocation_distance", "gripper_distance", "lower_bound_relocation"]:
        assert plan["metrics"][key] == pytest.approx(metrics[key]), key
    assert plan["metrics"]["planning_time_s"] >= 0.0


def test_every_planner_plans_a_hard_instance_validly():
    instance = hard_instance()
    bounds = msmcts.lower_bounds(instance)
    solved = 0
    for name in msmcts.planners():
        plan = msmcts.plan(instance, planner=name, seed=1, iterations=20_000, time_limit=30.0)
        assert plan["planner"] == name
        if not plan["solved"]:
            assert plan["actions"] == [] and plan["reason"], name
            continue
        solved += 1
        metrics = msmcts.validate(instance, plan)
        assert metrics["steps"] >= bounds["steps_tight"] >= bounds["steps"] == 8, name
        assert metrics["relocation_distance"] >= bounds["relocation"] - 1e-9, name
    assert solved >= 1


def test_the_hand_made_plan_has_the_metrics_computed_by_hand():
    metrics = msmcts.validate(SWAP, SWAP_PLAN)
    relocation = math.hypot(3, 3) + math.hypot(10, 10) + math.hypot(13, 7)
    home = (10.0, -2.0)
    points = [(5, 5), (2, 8), (15, 5), (5, 15), (2, 8), (15, 15)]
    gripper = sum(math.hypot(x - home[0], y - home[1]) for x, y in points)
    assert metrics["steps"] == 3
    assert metrics["relocation_distance"] == pytest.approx(relocation)
    assert metrics["gripper_distance"] == pytest.approx(gripper)
    assert metrics["lower_bound_relocation"] == pytest.approx(2 * math.hypot(10, 10))


def test_lower_bounds_of_the_swap():
    assert msmcts.lower_bounds(SWAP) == {
        "steps": 2,
        "relocation": pytest.approx(2 * math.hypot(10, 10)),
        "steps_tight": 3,
        "steps_tight_exact": True,
    }


def test_no_plan_is_a_result_with_a_reason_not_an_exception():
    plan = msmcts.plan(CYCLIC, iterations=1000)
    assert plan["solved"] is False
    assert plan["actions"] == []
    assert "cycle" in plan["reason"]
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(CYCLIC, plan)
    assert e.value.rule == "goal"


def test_an_empty_instance_has_an_empty_plan():
    empty = dict(SWAP, objects=[])
    plan = msmcts.plan(empty, iterations=10)
    assert plan["solved"] is True and plan["actions"] == []
    assert msmcts.validate(empty, plan)["steps"] == 0


def test_generate_gives_the_suite_instances_as_valid_dicts():
    a = msmcts.generate(6, 3, count=3)
    assert len(a) == 3
    assert a == msmcts.generate(6, 3, count=3), "same seed, same instances"
    assert a[0] == msmcts.generate(6, 3)[0]
    assert a[0] != a[1]
    assert msmcts.generate(6, 3, count=0) == []
    for inst in a:
        assert len(inst["objects"]) == 6
        assert msmcts.lower_bounds(inst)["steps"] <= 6


def test_render_svg_draws_the_scene_and_a_plan():
    scene = msmcts.render_svg(SWAP)
    story = msmcts.render_svg(SWAP, SWAP_PLAN)
    assert "<svg" in scene and "</svg>" in scene
    assert "<svg" in story and len(story) > len(scene)
    assert msmcts.render_svg(SWAP, None) == scene


# --- dicts and paths --------------------------------------------------------------------------


def test_same_seed_and_iterations_give_the_same_plan_from_a_dict_and_from_a_path(tmp_path):
    instance = hard_instance()
    path = write_json(tmp_path / "hard.json", instance)
    from_dict = msmcts.plan(instance, seed=5, iterations=20_000, time_limit=None)
    from_str = msmcts.plan(str(path), seed=5, iterations=20_000, time_limit=None)
    from_pathlike = msmcts.plan(path, seed=5, iterations=20_000, time_limit=None)
    assert from_dict["solved"]
    assert without_time(from_dict) == without_time(from_str) == without_time(from_pathlike)
    plan_path = write_json(tmp_path / "plan.json", from_dict)
    assert msmcts.validate(path, plan_path) == msmcts.validate(instance, from_dict)
    assert msmcts.render_svg(path, plan_path) == msmcts.render_svg(instance, from_dict)
    assert msmcts.lower_bounds(path) == msmcts.lower_bounds(instance)


def test_threads_search_the_stages_in_parallel_with_valid_reproducible_plans():
    instance = hard_instance()
    for planner in ["ms-mcts", "ms-mcts-fvs"]:
        two = msmcts.plan(instance, planner=planner, seed=3, iterations=100_000, threads=2)
        assert two["solved"], two
        # Validated on the way out, and again here by the judge.
        assert msmcts.validate(instance, two)["steps"] == len(two["actions"])
        again = msmcts.plan(instance, planner=planner, seed=3, iterations=100_000, threads=2)
        assert without_time(again) == without_time(two)
    # One thread is the default: the serial planner.
    one = msmcts.plan(instance, planner="ms-mcts", seed=3, iterations=100_000, threads=1)
    default = msmcts.plan(instance, planner="ms-mcts", seed=3, iterations=100_000)
    assert without_time(one) == without_time(default)


def test_tuples_and_ints_are_read_like_json_lists_and_numbers():
    inst = copy.deepcopy(SWAP)
    inst["workspace"] = {"width": 20, "depth": 20}
    inst["objects"][0]["start"] = (5, 5)
    assert msmcts.lower_bounds(inst) == msmcts.lower_bounds(SWAP)


def test_a_plan_may_carry_extra_keys():
    plan = dict(SWAP_PLAN, note="by hand", execution={"speed": 1.0})
    assert msmcts.validate(SWAP, plan)["steps"] == 3


# --- errors -----------------------------------------------------------------------------------


def swap_with(change):
    inst = copy.deepcopy(SWAP)
    change(inst)
    return inst


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda i: i["objects"][1].pop("goal"), "objects[1]: missing field `goal`"),
        (lambda i: i.update(x=1), "x: unknown field `x`"),
        (lambda i: i["objects"][0].update(colour="red"), "objects[0].colour: unknown field"),
        (
            lambda i: i["objects"][0].update(start=["x", 1]),
            'objects[0].start[0]: invalid type: string "x", expected f64',
        ),
        (lambda i: i.update(workspace=1), "workspace: invalid type: integer `1`"),
        (lambda i: i.pop("robot"), "instance: missing field `robot`"),
        (
            lambda i: i.update(object_radius=float("nan")),
            "object_radius: must be a finite number",
        ),
        (
            lambda i: i["objects"][0].update(goal=[float("inf"), 1.0]),
            "objects[0].goal[0]: must be a finite number",
        ),
        (lambda i: i["workspace"].update(width=1e7), "workspace.width: 10000000 is out of range"),
        (lambda i: i["workspace"].update(width=10**20), "workspace.width: 100000000000000000000"),
        (lambda i: i["workspace"].update(width=10**400), "workspace.width: is out of range"),
        (lambda i: i["workspace"].update(depth=-1.0), "workspace.depth: must be positive"),
        (lambda i: i["robot"].update(home=[10.0, 1.0]), "robot.home: the home must be in front"),
        (lambda i: i["robot"].update(path_width=1.0), "robot.path_width: 1 is below"),
        (lambda i: i["objects"][1].update(id="a"), 'objects[1].id: duplicate id "a"'),
        (lambda i: i["objects"][1].update(id=""), "objects[1].id: must not be empty"),
        (lambda i: i["objects"][1].update(start=[5.5, 5.0]), "objects[1].start: overlaps"),
        (lambda i: i["objects"][0].update(goal=[0.5, 10.0]), "objects[0].goal: disc of radius"),
        (lambda i: i["objects"][0].update(start={1, 2}), "objects[0].start: cannot be read as JSON"),
        (lambda i: i["robot"].update({3: 4}), "robot: keys must be strings, got int"),
    ],
)
def test_bad_instances_raise_value_error_naming_the_field(change, message):
    inst = swap_with(change)
    for call in [
        lambda: msmcts.plan(inst, iterations=10),
        lambda: msmcts.validate(inst, SWAP_PLAN),
        lambda: msmcts.lower_bounds(inst),
        lambda: msmcts.render_svg(inst),
    ]:
        with pytest.raises(ValueError) as e:
            call()
        assert not isinstance(e.value, msmcts.InvalidPlan)
        assert str(e.value).startswith(message), str(e.value)


def test_nesting_without_end_is_an_error_not_a_crash():
    deep = []
    deep.append(deep)
    inst = swap_with(lambda i: i.update(objects=deep))
    with pytest.raises(ValueError, match="nested more than 128 levels"):
        msmcts.lower_bounds(inst)


def test_bad_files_name_the_path(tmp_path):
    missing = tmp_path / "missing.json"
    with pytest.raises(ValueError, match=r"missing\.json: cannot read the file"):
        msmcts.plan(missing)
    broken = tmp_path / "broken.json"
    broken.write_text('{"workspace": ')
    with pytest.raises(ValueError) as e:
        msmcts.lower_bounds(str(broken))
    assert str(e.value).startswith(f"{broken}: ")
    bad = write_json(tmp_path / "bad.json", swap_with(lambda i: i["objects"][1].pop("goal")))
    with pytest.raises(ValueError) as e:
        msmcts.lower_bounds(bad)
    assert str(e.value).startswith(f"{bad}: objects[1]: missing field `goal` at line ")
    bad_plan = write_json(tmp_path / "plan.json", {"solved": True, "actions": [{"object": "a"}]})
    with pytest.raises(ValueError, match=r"plan\.json: actions\[0\]: missing field `from`"):
        msmcts.validate(SWAP, bad_plan)


def test_json_text_is_not_taken_for_a_path():
    with pytest.raises(ValueError, match=r"json\.loads"):
        msmcts.plan(json.dumps(SWAP))


@pytest.mark.parametrize("value", [3, 2.5, None, [SWAP], b"x.json"])
def test_an_instance_of_the_wrong_type_is_a_type_error(value):
    with pytest.raises(TypeError, match="instance: expected a dict or a path"):
        msmcts.plan(value)
    with pytest.raises(TypeError, match="plan: expected a dict or a path"):
        msmcts.validate(SWAP, value)


@pytest.mark.parametrize(
    "plan, message",
    [
        ({"actions": []}, "plan: missing field `solved`"),
        ({"solved": True}, "plan: missing field `actions`"),
        ({"solved": True, "actions": [{"object": "a", "from": [5, 5]}]}, "actions[0]: missing"),
        ({"solved": "yes", "actions": []}, "solved: invalid type"),
    ],
)
def test_bad_plans_raise_value_error_naming_the_field(plan, message):
    with pytest.raises(ValueError) as e:
        msmcts.validate(SWAP, plan)
    assert not isinstance(e.value, msmcts.InvalidPlan)
    assert str(e.value).startswith(message), str(e.value)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"planner": "nope"}, ValueError, 'planner: unknown planner "nope" (known: ms-mcts'),
        ({"seed": -1}, ValueError, "seed: must be an integer from 0 to"),
        ({"seed": 2**64}, ValueError, "seed: must be an integer from 0 to"),
        ({"seed": 1.5}, TypeError, "seed: expected an int, got float"),
        ({"seed": True}, TypeError, "seed: expected an int, got bool"),
        ({"iterations": -5}, ValueError, "iterations: must be an integer from 0 to"),
        ({"threads": 0}, ValueError, "threads: must be between 1 and 64, got 0"),
        ({"threads": 65}, ValueError, "threads: must be between 1 and 64, got 65"),
        ({"threads": 2**64}, ValueError, "threads: must be an integer from 0 to"),
        (
            {"threads": 2, "planner": "birrt-mrs"},
            ValueError,
            "threads: birrt-mrs plans on one thread; more than one thread applies to the MS-MCTS",
        ),
        ({"threads": True}, TypeError, "threads: expected an int, got bool"),
        ({"threads": 1.0}, TypeError, "threads: expected an int, got float"),
        ({"time_limit": None}, ValueError, "time_limit: None is allowed only with iterations"),
        ({"time_limit": 0.0}, ValueError, "time_limit: must be a positive number"),
        ({"time_limit": -1}, ValueError, "time_limit: must be a positive number"),
        ({"time_limit": float("nan")}, ValueError, "time_limit: must be a positive number"),
        ({"time_limit": 2e6}, ValueError, "time_limit: must be a positive number"),
        ({"time_limit": "1"}, TypeError, ""),
    ],
)
def test_bad_plan_arguments(kwargs, error, message):
    with pytest.raises(error) as e:
        msmcts.plan(SWAP, **kwargs)
    assert str(e.value).startswith(message), str(e.value)


@pytest.mark.parametrize(
    "args, kwargs, error, message",
    [
        ((0, 0), {}, ValueError, "objects: must be between 1 and 1000, got 0"),
        ((1001, 0), {}, ValueError, "objects: must be between 1 and 1000, got 1001"),
        ((40, 0), {}, ValueError, "objects: cannot generate an instance with 40 objects"),
        ((4, -1), {}, ValueError, "seed: must be an integer"),
        ((4, 0), {"count": -1}, ValueError, "count: must be an integer"),
        ((4, 0), {"obstacles": 101}, ValueError, "obstacles: must be at most 100, got 101"),
        ((4, 0), {"obstacles": -1}, ValueError, "obstacles: must be an integer"),
        ((4, 0), {"obstacles": 1.0}, TypeError, "obstacles: expected an int, got float"),
        (("4", 0), {}, TypeError, "objects: expected an int, got str"),
    ],
)
def test_bad_generate_arguments(args, kwargs, error, message):
    with pytest.raises(error) as e:
        msmcts.generate(*args, **kwargs)
    assert str(e.value).startswith(message), str(e.value)
    assert msmcts.generate(4, 0, obstacles=0) == msmcts.generate(4, 0)


def broken_plan(actions):
    return {"solved": True, "actions": actions}


@pytest.mark.parametrize(
    "actions, step, rule, words",
    [
        # a straight to its goal: placing it sweeps through b.
        ([{"object": "a", "from": [5, 5], "to": [15, 15]}], 0, "place-tunnel", "blocked by"),
        ([{"object": "a", "from": [6, 5], "to": [2, 8]}], 0, "from", "is at (5, 5)"),
        ([{"object": "a", "from": [5, 5], "to": [15, 5.5]}], 0, "to", "overlaps"),
        ([{"object": "a", "from": [5, 5], "to": [-3, 8]}], 0, "to", "outside the floor"),
        (SWAP_PLAN["actions"][:2], 2, "goal", "not at its goal"),
        (
            SWAP_PLAN["actions"] + [{"object": "z", "from": [1, 1], "to": [2, 2]}],
            3,
            "unknown-object",
            'unknown object "z"',
        ),
    ],
)
def test_invalid_plans_raise_invalid_plan_with_step_and_rule(actions, step, rule, words):
    plan = broken_plan(actions)
    for call in [lambda: msmcts.validate(SWAP, plan), lambda: msmcts.render_svg(SWAP, plan)]:
        with pytest.raises(msmcts.InvalidPlan) as e:
            call()
        assert isinstance(e.value, ValueError)
        assert (e.value.step, e.value.rule) == (step, rule)
        assert words in e.value.message
        assert str(e.value) == e.value.message


def test_a_picking_tunnel_blocked_by_another_object():
    # a in front of b: picking b first sweeps through a.
    inst = copy.deepcopy(SWAP)
    inst["objects"][0]["start"] = [15.0, 2.0]
    inst["objects"][1]["start"] = [15.0, 8.0]
    plan = broken_plan([{"object": "b", "from": [15, 8], "to": [5, 15]}])
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(inst, plan)
    assert (e.value.step, e.value.rule) == (0, "pick-tunnel")


# --- the command line's JSON ------------------------------------------------------------------


def cli():
    named = os.environ.get("MSMCTS_BIN")
    candidates = [pathlib.Path(named)] if named else []
    candidates.append(REPO / "target" / "release" / "msmcts")
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return str(path)
    pytest.skip("no msmcts binary (set MSMCTS_BIN or build target/release/msmcts)")


def test_a_plan_round_trips_through_the_command_line_json(tmp_path):
    binary = cli()
    instance = hard_instance()
    inst_path = write_json(tmp_path / "hard.json", instance)
    cli_plan_path = tmp_path / "cli-plan.json"
    args = ["--seed", "3", "--iterations", "20000", "--time-limit", "60"]
    run = subprocess.run(
        [binary, "plan", str(inst_path), *args, "--output", str(cli_plan_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    cli_plan = json.loads(cli_plan_path.read_text())
    py_plan = msmcts.plan(instance, seed=3, iterations=20_000, time_limit=60.0)
    # The same plan, key for key, in the same key order; only the time differs.
    assert without_time(py_plan) == without_time(cli_plan)
    assert list(py_plan) == list(cli_plan)
    assert list(py_plan["metrics"]) == list(cli_plan["metrics"])
    # The CLI's plan is valid for the package, and the package's for the CLI.
    py_metrics = msmcts.validate(inst_path, cli_plan_path)
    py_plan_path = write_json(tmp_path / "py-plan.json", py_plan)
    run = subprocess.run(
        [binary, "validate", str(inst_path), str(py_plan_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout) == py_metrics
    # Generated instances are the CLI's.
    run = subprocess.run(
        [binary, "generate", "--objects", "8", "--seed", "0", "--count", "2", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert json.loads((tmp_path / "paper-n8-s0-1.json").read_text()) == instance


def test_errors_read_as_the_command_line_s(tmp_path):
    binary = cli()
    inst_path = write_json(tmp_path / "inst.json", SWAP)
    cases = [
        (write_json(tmp_path / "a.json", swap_with(lambda i: i["objects"][1].pop("goal"))), None),
        (write_json(tmp_path / "b.json", swap_with(lambda i: i.update(x=1))), None),
        (write_json(tmp_path / "c.json", swap_with(lambda i: i["robot"].update(path_width=1.0))), None),
        (inst_path, write_json(tmp_path / "p.json", {"solved": True, "actions": [{"object": "a"}]})),
    ]
    for inst, plan in cases:
        plan = plan or write_json(tmp_path / "ok-plan.json", SWAP_PLAN)
        run = subprocess.run(
            [binary, "validate", str(inst), str(plan)], capture_output=True, text=True, check=False
        )
        assert run.returncode == 2
        with pytest.raises(ValueError) as e:
            msmcts.validate(inst, plan)
        # The file's message is the CLI's, word for word.
        assert run.stderr.strip() == f"error: {e.value}"
        # A dict's message is the CLI's without the file prefix (and without line and column,
        # which only text has).
        source = json.loads(pathlib.Path(plan if inst == inst_path else inst).read_text())
        with pytest.raises(ValueError) as d:
            if inst == inst_path:
                msmcts.validate(SWAP, source)
            else:
                msmcts.validate(source, SWAP_PLAN)
        prefix = f"error: {plan if inst == inst_path else inst}: "
        cli_message = run.stderr.strip()[len(prefix) :]
        assert cli_message.split(" at line ")[0] == str(d.value)
    broken = broken_plan([{"object": "a", "from": [5, 5], "to": [15, 15]}])
    broken_path = write_json(tmp_path / "broken.json", broken)
    run = subprocess.run(
        [binary, "validate", str(inst_path), str(broken_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 1
    report = json.loads(run.stdout)
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(SWAP, broken)
    assert (report["step"], report["rule"], report["message"]) == (
        e.value.step,
        e.value.rule,
        e.value.message,
    )


# --- Ctrl-C and the GIL -----------------------------------------------------------------------


def test_sigint_interrupts_an_anytime_plan_with_keyboard_interrupt():
    instance = hard_instance()
    assert threading.current_thread() is threading.main_thread()
    timer = threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,))
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # Anytime: without the interrupt this runs its whole 20 s budget.
            msmcts.plan(instance, anytime=True, time_limit=20.0)
    finally:
        timer.cancel()
    elapsed = time.monotonic() - started
    # Far inside the budget (the interrupt is honoured within about 0.1 s of 0.3 s; the bound is
    # loose because the machine may be loaded).
    assert elapsed < 5.0, elapsed
    # The package is still usable afterwards.
    assert msmcts.plan(SWAP, iterations=2000)["solved"]


def test_other_python_threads_run_while_a_plan_runs():
    instance = hard_instance()
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        started = time.monotonic()
        plan = msmcts.plan(instance, anytime=True, time_limit=1.0)
        ended = time.monotonic()
    finally:
        stop.set()
        thread.join()
    assert plan["solved"]
    during = [t for t in ticks if started < t < ended]
    # Holding the GIL for the whole call would leave at most a tick or two inside it; released,
    # the other thread ticks every 5 ms of the 1 s budget.
    assert len(during) >= 20, (len(during), ended - started)


# --- execution (minimal retrieval) ----------------------------------------------------------

HOME = (10.0, -2.0)


def unit(p):
    dx, dy = p[0] - HOME[0], p[1] - HOME[1]
    n = math.hypot(dx, dy)
    return dx / n, dy / n


def test_planned_actions_carry_their_reach_and_six_waypoints():
    plan = msmcts.plan(SWAP, seed=7, iterations=20_000)
    assert plan["solved"] is True
    for a in plan["actions"]:
        rho = a["retrieval_reach"]
        near = min(math.dist(a["from"], HOME), math.dist(a["to"], HOME))
        assert 0.0 <= rho <= near + 1e-9, a
        w = a["waypoints"]
        assert len(w) == 6, a
        (uf, ut) = unit(a["from"]), unit(a["to"])
        expected = [
            HOME,
            a["from"],
            (HOME[0] + rho * uf[0], HOME[1] + rho * uf[1]),
            (HOME[0] + rho * ut[0], HOME[1] + rho * ut[1]),
            a["to"],
            HOME,
        ]
        for got, want in zip(w, expected):
            assert got == pytest.approx(list(want), abs=1e-9), a
    m = plan["metrics"]
    assert m["full_retrieval_gripper_distance"] == pytest.approx(2 * m["gripper_distance"])
    assert m["executed_gripper_distance"] <= m["full_retrieval_gripper_distance"] + 1e-9
    # The executed distance by hand: 2 (d_f + d_t) - rho (2 - |theta_t - theta_f|) per action.
    executed = 0.0
    for a in plan["actions"]:
        tf = math.atan2(a["from"][1] - HOME[1], a["from"][0] - HOME[0])
        tt = math.atan2(a["to"][1] - HOME[1], a["to"][0] - HOME[0])
        d = math.dist(a["from"], HOME) + math.dist(a["to"], HOME)
        executed += 2 * d - a["retrieval_reach"] * (2 - abs(tt - tf))
    assert m["executed_gripper_distance"] == pytest.approx(executed)
    metrics = msmcts.validate(SWAP, plan)
    assert metrics["executed_gripper_distance"] == pytest.approx(m["executed_gripper_distance"])
    assert metrics["full_retrieval_gripper_distance"] == pytest.approx(
        m["full_retrieval_gripper_distance"]
    )


def test_a_plan_without_reaches_validates_without_the_executed_distance():
    metrics = msmcts.validate(SWAP, SWAP_PLAN)
    assert "executed_gripper_distance" not in metrics
    assert metrics["full_retrieval_gripper_distance"] == pytest.approx(2 * metrics["gripper_distance"])


# a turns from (4, 10) to (16, 10) past b at (10, 12), which limits the reach to
# sqrt((13 + 1e-4)^2 - 4) - 1: the far corners of the turning rectangle (width 4, length
# rho + 1) sweep the circle of radius sqrt((rho + 1)^2 + 4) about the home, 14 from b's centre.
LIMITING = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [
        {"id": "a", "start": [4.0, 10.0], "goal": [16.0, 10.0]},
        {"id": "b", "start": [10.0, 12.0], "goal": [10.0, 12.0]},
    ],
}
LIMITING_FREE = math.sqrt(13.0001**2 - 4.0) - 1.0


def limiting_action(rho, waypoints=True):
    uf, ut = unit((4.0, 10.0)), unit((16.0, 10.0))
    a = {"object": "a", "from": [4.0, 10.0], "to": [16.0, 10.0], "retrieval_reach": rho}
    if waypoints:
        a["waypoints"] = [
            list(HOME),
            [4.0, 10.0],
            [HOME[0] + rho * uf[0], HOME[1] + rho * uf[1]],
            [HOME[0] + rho * ut[0], HOME[1] + rho * ut[1]],
            [16.0, 10.0],
            list(HOME),
        ]
    return a


def test_the_planned_reach_stops_at_the_limiting_disc_and_a_higher_one_is_rotation_blocked():
    plan = msmcts.plan(LIMITING, iterations=2000)
    assert plan["solved"] is True and len(plan["actions"]) == 1
    rho = plan["actions"][0]["retrieval_reach"]
    assert LIMITING_FREE - 1e-3 <= rho <= LIMITING_FREE, rho
    assert msmcts.validate(LIMITING, broken_plan([limiting_action(rho)]))["steps"] == 1
    raised = broken_plan([limiting_action(rho + 0.01)])
    for call in [lambda: msmcts.validate(LIMITING, raised), lambda: msmcts.render_svg(LIMITING, raised)]:
        with pytest.raises(msmcts.InvalidPlan) as e:
            call()
        assert (e.value.step, e.value.rule) == (0, "rotation-blocked")
        assert '"b"' in e.value.message, e.value.message


def test_a_reach_out_of_range_and_wrong_waypoints_are_invalid():
    # The nearer distance from the home is sqrt(180) = 13.42.
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(LIMITING, broken_plan([limiting_action(13.5, waypoints=False)]))
    assert (e.value.step, e.value.rule) == (0, "reach-out-of-range")
    wrong = limiting_action(5.0)
    wrong["waypoints"][2] = [10.0, 3.0]
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(LIMITING, broken_plan([wrong]))
    assert (e.value.step, e.value.rule) == (0, "waypoints-mismatch")
    short = limiting_action(5.0)
    short["waypoints"].pop()
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(LIMITING, broken_plan([short]))
    assert (e.value.step, e.value.rule) == (0, "waypoints-mismatch")


# --- static obstacles -------------------------------------------------------------------------

SHELF_WITH_OBSTACLES = REPO / "examples" / "shelf-with-obstacles.json"

# a's placing tunnel at its goal passes the post: no plan exists.
POSTED = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [{"id": "a", "start": [5.0, 5.0], "goal": [10.0, 15.0]}],
    "obstacles": [{"id": "post", "shape": "disc", "center": [10.0, 8.0], "radius": 0.8}],
}


def test_an_instance_with_obstacles_plans_and_validates():
    instance = json.loads(SHELF_WITH_OBSTACLES.read_text())
    assert len(instance["obstacles"]) == 4
    for source in [instance, SHELF_WITH_OBSTACLES]:
        plan = msmcts.plan(source, seed=0, iterations=5000)
        assert plan["solved"] is True, plan.get("reason")
        metrics = msmcts.validate(source, plan)
        assert metrics["steps"] == len(plan["actions"]) >= msmcts.lower_bounds(source)["steps"]
        assert all(len(a["waypoints"]) == 6 for a in plan["actions"])
        assert "obstacle" in msmcts.render_svg(source, plan)


def test_a_tunnel_through_an_obstacle_is_invalid_and_names_it():
    # Without the post, a straight to its goal is the plan; with it, the placing tunnel is blocked.
    free = dict(POSTED, obstacles=[])
    plan = broken_plan([{"object": "a", "from": [5, 5], "to": [10, 15]}])
    assert msmcts.validate(free, plan)["steps"] == 1
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(POSTED, plan)
    assert (e.value.step, e.value.rule) == (0, "place-tunnel")
    assert 'obstacle "post"' in e.value.message
    # A buffer on the post overlaps it.
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(POSTED, broken_plan([{"object": "a", "from": [5, 5], "to": [10.5, 8.5]}]))
    assert (e.value.step, e.value.rule) == (0, "to")
    assert 'overlaps obstacle "post"' in e.value.message


def test_an_instance_the_obstacles_make_unsolvable_is_unsolved_with_its_reason():
    plan = msmcts.plan(POSTED, iterations=1_000_000, time_limit=60.0)
    assert plan["solved"] is False and plan["actions"] == []
    assert plan["reason"].startswith("no plan exists"), plan["reason"]
    assert 'object "a"' in plan["reason"] and 'obstacle "post"' in plan["reason"]
    # Answered before any planning: far less than the budget (no timing asserted beyond that).
    assert "metrics" not in plan


@pytest.mark.parametrize(
    "obstacle, message",
    [
        ({"radius": -1}, "obstacles[0].radius: must be positive, got -1"),
        ({"center": [10.0, 25.0]}, "obstacles[0].center: "),
        ({"center": [5.0, 5.0]}, 'obstacles[0].center: the disc overlaps the start of objects[0] ("a")'),
        ({"shape": "triangle"}, 'obstacles[0].shape: unknown shape "triangle"'),
        ({"id": "a"}, 'obstacles[0].id: duplicate id "a" (also objects[0])'),
        ({"radius": float("inf")}, "obstacles[0].radius: must be a finite number"),
    ],
)
def test_bad_obstacles_raise_value_error_naming_the_field(obstacle, message):
    instance = copy.deepcopy(POSTED)
    instance["obstacles"][0].update(obstacle)
    with pytest.raises(ValueError) as e:
        msmcts.plan(instance, iterations=10)
    assert str(e.value).startswith(message), str(e.value)
    assert not isinstance(e.value, msmcts.InvalidPlan)


def test_generate_with_obstacles_keeps_the_objects_and_adds_valid_obstacles():
    plain = msmcts.generate(6, 3, count=3)
    with_obstacles = msmcts.generate(6, 3, count=3, obstacles=3)
    assert with_obstacles == msmcts.generate(6, 3, count=3, obstacles=3), "same seed, same instances"
    for a, b in zip(plain, with_obstacles):
        assert "obstacles" not in a
        assert b["objects"] == a["objects"]
        ids = [o["id"] for o in b["obstacles"]]
        assert ids == ["obs0", "obs1", "obs2"]
        assert all(o["shape"] in ("disc", "box") for o in b["obstacles"])
        # Each is a valid instance (reading it checks every obstacle) the obstacles leave
        # solvable; the lower bounds ignore obstacles.
        assert msmcts.lower_bounds(b) == msmcts.lower_bounds(a)
    plan = msmcts.plan(with_obstacles[0], seed=0, iterations=5000)
    assert plan["solved"] is True, plan.get("reason")
    msmcts.validate(with_obstacles[0], plan)


def test_generate_warns_when_an_instance_has_no_room_for_every_obstacle():
    with pytest.warns(UserWarning, match=r"paper-n8-s0-k100-0: \d+ of 100 obstacles"):
        (instance,) = msmcts.generate(8, 0, obstacles=100)
    assert 0 < len(instance["obstacles"]) < 100
    msmcts.lower_bounds(instance)  # a valid instance


def test_generated_obstacle_instances_are_the_command_line_s(tmp_path):
    binary = cli()
    run = subprocess.run(
        [binary, "generate", "--objects", "6", "--seed", "3", "--count", "3", "--obstacles", "3",
         "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    mine = msmcts.generate(6, 3, count=3, obstacles=3)
    for i, instance in enumerate(mine):
        assert json.loads((tmp_path / f"paper-n6-s3-k3-{i}.json").read_text()) == instance
    run = subprocess.run(
        [binary, "generate", "--objects", "8", "--seed", "0", "--obstacles", "100"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    with pytest.warns(UserWarning) as w:
        assert json.loads(run.stdout) == msmcts.generate(8, 0, obstacles=100)[0]
    assert run.stderr.strip() == "note: " + str(w[0].message)


def test_generate_scaled_gives_the_command_line_s_scaled_suite(tmp_path):
    # The scaled floor grows with the objects: side max(20, sqrt(400 n / density)).
    (default,) = msmcts.generate(24, 1, scaled=True)
    assert default == msmcts.generate(24, 1, scaled=True, density=6)[0]
    assert default["workspace"]["width"] == pytest.approx(40.0)
    (hard,) = msmcts.generate(24, 1, scaled=True, density=8)
    assert hard["workspace"]["width"] == pytest.approx((50 * 24) ** 0.5)
    assert len(hard["objects"]) == 24
    assert msmcts.generate(6, 3, scaled=True) == msmcts.generate(6, 3), "6 objects: the paper's floor"
    for bad in (0, -1.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=r"^density: "):
            msmcts.generate(24, 1, scaled=True, density=bad)
    with pytest.raises(ValueError, match=r"^density: only with scaled=True"):
        msmcts.generate(24, 1, density=8)
    binary = cli()
    for flags, name in ((["--density", "8"], "scaled-n24-s1-d8"), ([], "scaled-n24-s1")):
        run = subprocess.run(
            [binary, "generate", "--objects", "24", "--seed", "1", "--count", "2", "--scaled",
             *flags, "--out", str(tmp_path)],
            capture_output=True,
            text=True,
            check=False,
        )
        assert run.returncode == 0, run.stderr
        mine = msmcts.generate(24, 1, count=2, scaled=True, density=8 if flags else None)
        for i, instance in enumerate(mine):
            assert json.loads((tmp_path / f"{name}-{i}.json").read_text()) == instance


def test_every_plan_reports_its_optimality_gap():
    (instance,) = msmcts.generate(24, 1, scaled=True, density=8)
    plan = msmcts.plan(instance, seed=0, iterations=2000)
    assert plan["solved"] is True, plan.get("reason")
    m = plan["metrics"]
    assert m["optimality_gap"] == m["steps"] - m["lower_bound_steps_tight"] >= 0
    assert msmcts.validate(instance, plan)["optimality_gap"] == m["optimality_gap"]


def test_the_notebook_plans_the_shelf_with_obstacles(tmp_path):
    # Without matplotlib it plans, checks and prints, and says it skips the drawing; with it, it
    # writes the picture.
    out = tmp_path / "plan.png"
    run = subprocess.run(
        [sys.executable, str(REPO / "examples" / "notebook.py"), str(out)],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert "steps (at least" in run.stdout and "turning at reach" in run.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "skipping the drawing" in run.stdout
    else:
        assert out.stat().st_size > 0


# --- walls ---------------------------------------------------------------------------------

# b's start tunnel crosses the left wall (its far corner is at x = -0.22).
BY_THE_WALL = {
    "workspace": {"width": 20.0, "depth": 20.0},
    "robot": {"home": [10.0, -2.0], "path_width": 4.0},
    "object_radius": 1.0,
    "objects": [{"id": "b", "start": [2.0, 10.0], "goal": [10.0, 10.0]}],
}


def test_check_walls_makes_a_tunnel_across_a_wall_unsolvable_at_once():
    free = msmcts.plan(BY_THE_WALL, iterations=500, time_limit=None)
    assert free["solved"]
    t0 = time.monotonic()
    walls = msmcts.plan(BY_THE_WALL, check_walls=True)
    assert time.monotonic() - t0 < 2.0
    assert not walls["solved"]
    assert '"b"' in walls["reason"] and "left wall" in walls["reason"]
    # The instance's own flag, and False overriding it.
    flagged = dict(BY_THE_WALL, check_walls=True)
    assert not msmcts.plan(flagged)["solved"]
    assert msmcts.plan(flagged, check_walls=False, iterations=500, time_limit=None)["solved"]
    # The judge names the wall.
    assert msmcts.validate(BY_THE_WALL, free)["steps"] == 1
    with pytest.raises(msmcts.InvalidPlan) as e:
        msmcts.validate(BY_THE_WALL, free, check_walls=True)
    assert e.value.rule == "pick-tunnel" and "left wall" in e.value.message
    with pytest.raises(msmcts.InvalidPlan):
        msmcts.validate(flagged, free)
    assert msmcts.lower_bounds(flagged, check_walls=True)["steps"] == 1


def test_heights_are_read_and_checked():
    ok = dict(SWAP, object_height=2.0, shelf_height=2.5)
    assert msmcts.lower_bounds(ok)["steps"] == 2
    with pytest.raises(ValueError, match="shelf_height"):
        msmcts.plan(dict(SWAP, object_height=3.0, shelf_height=3.0))
    with pytest.raises(ValueError, match="check_walls"):
        msmcts.plan(dict(SWAP, check_walls="yes"))
    with pytest.raises(TypeError):
        msmcts.plan(SWAP, check_walls="yes")
