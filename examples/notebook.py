# %% [markdown]
# # Plan, check and draw a shelf rearrangement from Python
#
# A script in notebook cells (`# %%`: Jupyter, VS Code and Spyder run it cell by cell; `python
# examples/notebook.py [OUT.png]` runs it whole). It needs the package (`pip install ./python`)
# and, for the pictures, matplotlib (`pip install matplotlib`); without matplotlib it plans,
# checks and prints, and skips the drawing.
#
# The instance is `examples/shelf-with-obstacles.json`: four discs to rearrange around four
# static obstacles (a disc and three boxes, two of them rotated; docs/MODEL.md, *Static
# obstacles*). Everything drawn comes from the instance and the plan dicts themselves: the floor,
# the home, the obstacles, the discs; for each action its two tunnels (docs/MODEL.md, *Tunnels
# and tolerances*: the rectangle of width `path_width` from the home towards the point,
# `|p - home| + r` long) and its executed motion (docs/MODEL.md, *Execution*): retract along the
# picking tunnel to the action's `retrieval_reach`, turn on the arc of that radius about the
# home, extend along the placing tunnel, as given by the action's six `waypoints`.

# %%
import json
import math
import pathlib
import sys

import msmcts

try:
    HERE = pathlib.Path(__file__).resolve().parent
except NameError:  # a notebook kernel: run from the repository root or from examples/
    HERE = next(p for p in [pathlib.Path("examples"), pathlib.Path(".")]
                if (p / "shelf-with-obstacles.json").exists())
INSTANCE = HERE / "shelf-with-obstacles.json"

instance = json.loads(INSTANCE.read_text())  # a dict; msmcts.plan(INSTANCE, ...) reads it too
plan = msmcts.plan(instance, seed=0, iterations=20_000)  # the same plan on every machine
if not plan["solved"]:
    sys.exit(f"no plan: {plan['reason']}")
metrics = msmcts.validate(instance, plan)  # raises msmcts.InvalidPlan if a rule is broken
bounds = msmcts.lower_bounds(instance)
print(f"{plan['planner']}: {metrics['steps']} steps (at least {bounds['steps_tight']}), "
      f"relocation {metrics['relocation_distance']:.2f} (at least {bounds['relocation']:.2f}), "
      f"executed gripper distance {metrics['executed_gripper_distance']:.2f} "
      f"(full retrieval {metrics['full_retrieval_gripper_distance']:.2f})")
for k, a in enumerate(plan["actions"]):
    print(f"  step {k}: {a['object']} ({a['from'][0]:.2f}, {a['from'][1]:.2f}) -> "
          f"({a['to'][0]:.2f}, {a['to'][1]:.2f}), turning at reach {a['retrieval_reach']:.2f}")

# %%
try:
    import matplotlib

    if "ipykernel" not in sys.modules:
        matplotlib.use("Agg")  # run as a script: draw into a file
    import matplotlib.pyplot as plt
    from matplotlib.patches import Arc, Circle, FancyArrowPatch, Polygon, Rectangle
except ImportError:
    plt = None
    print("matplotlib is not installed: skipping the drawing (pip install matplotlib)")


def radius(instance, obj):
    return obj.get("radius", instance["object_radius"])


def tunnel(instance, p, r):
    """The corners of the tunnel T(p) for a disc of radius r."""
    hx, hy = instance["robot"]["home"]
    half = 0.5 * instance["robot"]["path_width"]
    dx, dy = p[0] - hx, p[1] - hy
    length = math.hypot(dx, dy)
    ux, uy = (dx / length, dy / length) if length > 0 else (0.0, 1.0)
    nx, ny = -uy * half, ux * half
    end = (hx + ux * (length + r), hy + uy * (length + r))
    return [(hx + nx, hy + ny), (end[0] + nx, end[1] + ny),
            (end[0] - nx, end[1] - ny), (hx - nx, hy - ny)]


def box_corners(o):
    """The four corners of a box obstacle, rotated by its angle (counter-clockwise, radians)."""
    (cx, cy), (hx, hy) = o["center"], o["half_extents"]
    c, s = math.cos(o.get("angle", 0.0)), math.sin(o.get("angle", 0.0))
    return [(cx + c * x - s * y, cy + s * x + c * y)
            for x, y in [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]]


def draw_obstacles(ax, instance):
    for o in instance.get("obstacles", []):
        style = dict(facecolor="#b0b0b0", edgecolor="#404040", hatch="////", lw=0.8)
        if o["shape"] == "disc":
            ax.add_patch(Circle(o["center"], o["radius"], **style))
        else:
            ax.add_patch(Polygon(box_corners(o), closed=True, **style))
        ax.text(*o["center"], o["id"], ha="center", va="center", fontsize=5, color="#202020",
                bbox=dict(boxstyle="round,pad=0.1", facecolor="white", edgecolor="none", alpha=0.7))


def draw_execution(ax, instance, action, colour):
    """The executed motion: retract to the reach, the arc about the home, extend to the goal."""
    home, start, turn_from, turn_to, end, _ = action["waypoints"]
    rho = action["retrieval_reach"]
    ax.plot([start[0], turn_from[0]], [start[1], turn_from[1]], color=colour, lw=1.6)
    if rho > 0:
        angles = [math.degrees(math.atan2(p[1] - home[1], p[0] - home[0]))
                  for p in (turn_from, turn_to)]
        ax.add_patch(Arc(home, 2 * rho, 2 * rho, theta1=min(angles), theta2=max(angles),
                         color=colour, lw=1.6))
    ax.add_patch(FancyArrowPatch(turn_to, end, arrowstyle="-|>", mutation_scale=8,
                                 color=colour, lw=1.6, shrinkA=0, shrinkB=0))
    ax.plot(*zip(turn_from, turn_to), ls="none", marker="o", ms=2.5, color="black")


def draw_shelf(ax, instance, positions, colours, moved=None, action=None):
    ws = instance["workspace"]
    w, d = ws["width"], ws["depth"]
    hx, hy = instance["robot"]["home"]
    ax.add_patch(Rectangle((0, 0), w, d, facecolor="#f7f7f7", edgecolor="none"))
    ax.plot([0, 0, w, w], [0, d, d, 0], color="black", lw=1.5)  # side and back walls
    ax.plot([0, w], [0, 0], color="black", lw=0.8, ls=":")  # the open front
    ax.plot([hx], [hy], marker="s", color="black", ms=5)
    draw_obstacles(ax, instance)
    if action is not None:
        r = radius(instance, moved)
        for p, hatch in [(action["from"], None), (action["to"], "//")]:
            ax.add_patch(Polygon(tunnel(instance, p, r), closed=True, alpha=0.15,
                                 facecolor=colours[moved["id"]], edgecolor=colours[moved["id"]],
                                 hatch=hatch, lw=0.8))
    for obj in instance["objects"]:
        c, r = colours[obj["id"]], radius(instance, obj)
        ax.add_patch(Circle(obj["goal"], r, fill=False, ls="--", lw=0.8, edgecolor=c))
        ax.add_patch(Circle(positions[obj["id"]], r, facecolor=c, edgecolor="black", lw=0.6,
                            alpha=0.9 if moved is None or obj is moved else 0.55))
        x, y = positions[obj["id"]]
        ax.text(x, y, obj["id"], ha="center", va="center", fontsize=6)
    if action is not None:
        draw_execution(ax, instance, action, "black")
    ax.set_xlim(-1, w + 1)
    ax.set_ylim(min(hy, 0) - 1, d + 1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


if plt is not None:
    palette = plt.get_cmap("tab10")
    colours = {o["id"]: palette(i % 10) for i, o in enumerate(instance["objects"])}
    by_id = {o["id"]: o for o in instance["objects"]}
    positions = {o["id"]: tuple(o["start"]) for o in instance["objects"]}
    steps = plan["actions"]
    cols = 4
    rows = 1 + math.ceil(len(steps) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 3.2 * rows))
    axes = axes.ravel()
    draw_shelf(axes[0], instance, positions, colours)
    axes[0].set_title("start (goals dashed, obstacles hatched)", fontsize=8)
    # Every executed motion at once, each in its object's colour.
    goals = {o["id"]: tuple(o["goal"]) for o in instance["objects"]}
    draw_shelf(axes[1], instance, goals, colours)
    for a in steps:
        draw_execution(axes[1], instance, a, colours[a["object"]])
    axes[1].set_title("goal, and every executed motion", fontsize=8)
    for ax in axes[2:cols]:
        ax.axis("off")
    for k, a in enumerate(steps):
        ax = axes[cols + k]
        draw_shelf(ax, instance, positions, colours, moved=by_id[a["object"]], action=a)
        ax.set_title(f"step {k}: {a['object']}, turning at reach {a['retrieval_reach']:.1f}",
                     fontsize=8)
        positions[a["object"]] = tuple(a["to"])
    for ax in axes[cols + len(steps):]:
        ax.axis("off")
    fig.suptitle(f"{plan['planner']}: {metrics['steps']} steps, "
                 f"relocation {metrics['relocation_distance']:.1f}, executed gripper distance "
                 f"{metrics['executed_gripper_distance']:.1f} "
                 f"(full retrieval {metrics['full_retrieval_gripper_distance']:.1f})",
                 fontsize=10)
    fig.tight_layout()
    out = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "plan.png"
    if "ipykernel" in sys.modules:
        plt.show()
    else:
        fig.savefig(out, dpi=120)
        print(f"wrote {out}")
