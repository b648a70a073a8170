"""Multi-Stage MCTS rearrangement planning for discs and boxes in a shelf open at the front.

Instances and plans are dicts in the JSON formats of the command line (docs/MODEL.md,
*File formats*), or paths (``str`` or ``os.PathLike``) to such files; a ``str`` is always a path.
A box object carries ``shape: "box"``, ``half_extents``, ``start_angle`` and ``goal_angle``, and
its actions ``from_angle`` and ``to_angle`` (docs/MODEL.md, *Movable boxes*).
Bad input raises ``ValueError`` naming the field (or the file and the field) and the problem.
See docs/MODEL.md, *Python*. The 3D simulation is ``msmcts.sim`` (the ``sim`` extra).
"""

import os
from typing import Any, Dict, List, Optional, Union

__version__: str
__all__: List[str]

#: The planner ``plan`` uses when none is named.
DEFAULT_PLANNER: str

#: An instance or plan: a dict in the JSON format, or a path to a JSON file.
_Source = Union[Dict[str, Any], str, os.PathLike[str]]

class InvalidPlan(ValueError):
    """A plan that breaks a rule of the model (docs/MODEL.md, *Actions and plans*)."""

    #: Index of the offending action (the number of actions for the ``goal`` rule).
    step: int
    #: ``"from"``, ``"to"``, ``"pick-tunnel"``, ``"place-tunnel"``, ``"goal"``,
    #: ``"unknown-object"``, or an execution rule (docs/MODEL.md, *Execution*):
    #: ``"reach-out-of-range"``, ``"rotation-blocked"``, ``"waypoints-mismatch"``, and for a box
    #: turned inside the shelf without keeping its angle to the arm ``"grasp-angle"``
    #: (docs/MODEL.md, *Movable boxes*).
    rule: str
    #: The validator's sentence (also ``str(error)``).
    message: str

def plan(
    instance: _Source,
    planner: str = "ms-mcts-fvs",
    seed: int = 0,
    time_limit: Optional[float] = 60.0,
    iterations: Optional[int] = None,
    anytime: bool = False,
    threads: int = 1,
    check_walls: Optional[bool] = None,
) -> Dict[str, Any]:
    """Plans ``instance`` and returns the plan dict ``msmcts plan`` writes.

    ``{"solved": True, "actions": [{"object", "from", "to", "retrieval_reach", "waypoints"},
    ...], "metrics": {...}, "planner": ...}``, checked by the validator. Each action carries its
    execution (docs/MODEL.md, *Execution*): ``retrieval_reach``, the reach at which the robot
    turns, and ``waypoints``, six ``[x, y]`` points (home, from, the two ends of the turn's arc,
    to, home); the metrics include ``executed_gripper_distance`` and
    ``full_retrieval_gripper_distance``. When no plan is found, ``{"solved": False, "actions":
    [], "reason": ..., "planner": ...}`` (never an exception); an instance whose static
    obstacles make it unsolvable is answered at once, the reason naming the object and what
    blocks it.

    ``time_limit`` is wall-clock seconds (at most 1e6); ``None`` is allowed only with
    ``iterations``. With ``iterations`` and the same ``seed`` the plan is the same on every
    machine. ``anytime`` keeps improving until the budget ends. ``threads`` (1 to 64) searches
    every MS-MCTS stage with that many trees on as many threads, the iterations split evenly
    over them: the same seed and ``threads`` give the same plan, another ``threads`` in general
    another plan. More than 1 is for the MS-MCTS family only (``ms-mcts...``); 0, more than 64
    or more than 1 for another planner raises ``ValueError``. ``check_walls`` (``None``: the
    instance's ``"check_walls"``; a bool overrides it) keeps tunnels and turns clear of the side
    and back walls; a start or goal tunnel that crosses one makes the instance unsolvable,
    answered at once with the object and the wall in the reason.

    The GIL is released while planning; Ctrl-C raises ``KeyboardInterrupt`` within about 0.1 s.
    Raises ``ValueError`` for bad input and ``TypeError`` for an argument of the wrong type.
    """

def validate(
    instance: _Source, plan: _Source, check_walls: Optional[bool] = None
) -> Dict[str, Any]:
    """The metrics of a valid plan (those ``msmcts validate`` prints).

    Keys: ``steps``, ``relocation_distance``, ``gripper_distance``,
    ``full_retrieval_gripper_distance``, ``executed_gripper_distance`` (only when every action
    gives its ``retrieval_reach``), ``lower_bound_steps``, ``lower_bound_relocation``,
    ``lower_bound_steps_tight`` (and ``lower_bound_steps_tight_exact: False`` when that bound is
    not the exact one), ``optimality_gap`` (``steps - lower_bound_steps_tight``: 0 proves the
    plan optimal in steps; docs/MODEL.md, *Metrics and lower bounds*). Raises ``InvalidPlan``
    for a plan that breaks a rule (static obstacles and the three execution rules included),
    ``ValueError`` for bad input. The tolerance gives no shortcut (docs/MODEL.md, *Tunnels and tolerances*): each action is judged where its
    object stands, a ``to`` within ``1e-4`` of the object's goal at the goal, and a start within
    ``1e-4`` of its goal is the goal. ``check_walls``
    (``None``: the instance's value) also judges the walls; a crossing is reported under
    ``pick-tunnel``, ``place-tunnel`` or ``rotation-blocked`` naming the wall.
    """

def lower_bounds(instance: _Source, check_walls: Optional[bool] = None) -> Dict[str, Any]:
    """Lower bounds on any valid plan: ``steps``, ``relocation``, ``steps_tight`` and
    ``steps_tight_exact`` (docs/MODEL.md, *Metrics and lower bounds*)."""

def generate(
    objects: int,
    seed: int,
    count: int = 1,
    obstacles: int = 0,
    scaled: bool = False,
    density: Optional[float] = None,
    boxes: int = 0,
) -> List[Dict[str, Any]]:
    """Instances ``0 .. count-1`` of the paper's suite for ``objects`` objects and ``seed``, as
    instance dicts (those ``msmcts generate`` writes). With ``obstacles=K`` (0 to 100) each also
    gets ``K`` static obstacles ``obs0``, ``obs1``, ... around the same objects, as
    ``msmcts generate --obstacles K`` writes (docs/MODEL.md, *Static obstacles*); an instance
    with no room for all ``K`` keeps fewer and a ``UserWarning`` says so. With ``scaled=True``,
    the scaled suite instead: a square floor of side ``max(20, sqrt(400 objects / density))``,
    ``density`` (objects per 20 x 20 floor, any positive number; 8 is the paper's hard level) 6
    unless given, as ``msmcts generate --scaled [--density K]`` writes (docs/MODEL.md, *The
    benchmark suite*); ``density`` without ``scaled=True`` is a ``ValueError``. With ``boxes=B`` (0 to ``objects``) ``B``
    objects of each instance become movable boxes with the same centres (half extents and start
    and goal angles drawn from a seeded stream of their own), as ``msmcts generate --boxes B``
    writes (docs/MODEL.md, *Movable boxes*); the obstacles are drawn after the boxes; an object
    with no valid box draw in 1,000 tries stays a disc and a ``UserWarning`` names it."""

def render_svg(instance: _Source, plan: Optional[_Source] = None) -> str:
    """SVG text of the scene, or of ``plan`` step by step (validated first: an invalid plan
    raises ``InvalidPlan``); boxes are drawn at their poses."""

def planners() -> List[str]:
    """The planner names ``plan`` accepts, in the order the benchmark reports them."""
