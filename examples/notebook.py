# %% [markdown]
# # Plan, check and draw a shelf rearrangement from Python
#
# A script in notebook cells (`# %%`: Jupyter, VS Code and Spyder run it cell by cell; `python
# examples/notebook.py [OUT.png]` runs it whole). It needs the package (`pip install ./python`)
# and, for the pictures, matplotlib (`pip install matplotlib`); without matplotlib it plans,
# checks and prints, and skips the drawing.
#
# Everything drawn comes from the instance and the plan dicts themselves: the floor, the home,
# the discs, and for each action its two tunnels (docs/MODEL.md, *Tunnels and tolerances*): the
# rectangle of width `path_width` from the home towards the point, `|p - home| + r` long.

# %%
import math
import sys

import msmcts

instance = msmcts.generate(objects=8, seed=0, count=2)[1]  # a hard instance of the paper's suite
plan = msmcts.plan(instance, seed=0, iterations=20_000)  # the same plan on every machine
metrics = msmcts.validate(instance, plan)  # raises msmcts.InvalidPlan if a rule is broken
bounds = msmcts.lower_bounds(instance)
print(f"{plan['planner']}: {metrics['steps']} steps (at least {bounds['steps_tight']}), "
      f"relocation {metrics['relocation_distance']:.2f} (at least {bounds['relocation']:.2f}), "
      f"gripper {metrics['gripper_distance']:.2f}")
for k, a in enumerate(plan["actions"]):
    print(f"  step {k}: {a['object']} ({a['from'][0]:.2f}, {a['from'][1]:.2f}) -> "
          f"({a['to'][0]:.2f}, {a['to'][1]:.2f})")

# %%
try:
    import matplotlib

    if "ipykernel" not in sys.modules:
        matplotlib.use("Agg")  # run as a script: draw into a file
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch, Polygon, Rectangle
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


def draw_shelf(ax, instance, positions, colours, moved=None, action=None):
    ws = instance["workspace"]
    w, d = ws["width"], ws["depth"]
    hx, hy = instance["robot"]["home"]
    ax.add_patch(Rectangle((0, 0), w, d, facecolor="#f7f7f7", edgecolor="none"))
    ax.plot([0, 0, w, w], [0, d, d, 0], color="black", lw=1.5)  # side and back walls
    ax.plot([0, w], [0, 0], color="black", lw=0.8, ls=":")  # the open front
    ax.plot([hx], [hy], marker="s", color="black", ms=5)
    if action is not None:
        r = radius(instance, moved)
        for p, hatch in [(action["from"], None), (action["to"], "//")]:
            ax.add_patch(Polygon(tunnel(instance, p, r), closed=True, alpha=0.18,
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
        ax.add_patch(FancyArrowPatch(action["from"], action["to"], arrowstyle="-|>",
                                     mutation_scale=8, color="black", lw=1.0))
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
    axes[0].set_title("start (goals dashed)", fontsize=8)
    for ax in axes[1:cols]:
        ax.axis("off")
    for k, a in enumerate(steps):
        ax = axes[cols + k]
        draw_shelf(ax, instance, positions, colours, moved=by_id[a["object"]], action=a)
        ax.set_title(f"step {k}: {a['object']} (pick and place tunnels)", fontsize=8)
        positions[a["object"]] = tuple(a["to"])
    for ax in axes[cols + len(steps):]:
        ax.axis("off")
    fig.suptitle(f"{plan['planner']}: {metrics['steps']} steps, "
                 f"relocation {metrics['relocation_distance']:.1f}", fontsize=10)
    fig.tight_layout()
    out = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "plan.png"
    if "ipykernel" in sys.modules:
        plt.show()
    else:
        fig.savefig(out, dpi=120)
        print(f"wrote {out}")
