# The compiled core of msmcts; its API is that of the package (see msmcts/__init__.pyi).
from . import (
    DEFAULT_PLANNER as DEFAULT_PLANNER,
    InvalidPlan as InvalidPlan,
    __version__ as __version__,
    generate as generate,
    lower_bounds as lower_bounds,
    plan as plan,
    planners as planners,
    render_svg as render_svg,
    validate as validate,
)
