"""Multi-Stage MCTS rearrangement planning for discs and boxes in a shelf open at the front.

Instances and plans are dicts in the JSON formats of the command line (docs/MODEL.md,
*File formats*), or paths (``str`` or ``os.PathLike``) to such files; a ``str`` is always a path.
A box object carries ``shape: "box"``, ``half_extents``, ``start_angle`` and ``goal_angle``, and
its actions ``from_angle`` and ``to_angle`` (docs/MODEL.md, *Movable boxes*).
Bad input raises ``ValueError`` naming the field (or the file and the field) and the problem.
See docs/MODEL.md, *Python*.

The functions are those of the compiled core, ``msmcts._core``. The 3D simulation of plans is
the submodule ``msmcts.sim`` (``pip install "msmcts[sim]"``); importing ``msmcts`` never imports
it, nor MuJoCo.
"""

from ._core import (
    DEFAULT_PLANNER,
    InvalidPlan,
    __version__,
    generate,
    lower_bounds,
    plan,
    planners,
    render_svg,
    validate,
)

__all__ = [
    "__version__",
    "InvalidPlan",
    "DEFAULT_PLANNER",
    "generate",
    "lower_bounds",
    "plan",
    "planners",
    "render_svg",
    "validate",
]
