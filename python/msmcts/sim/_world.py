"""The MJCF world of an instance: the shelf, its objects and obstacles, and the arm of the linear
motion planner. Pure Python (no MuJoCo needed to build the XML).

Every length of the instance is in scene units; the XML is in metres, one scene unit being
``unit`` metres. Names: ``floor``, ``wall:left``, ``wall:right``, ``wall:back``, ``ceiling``,
``table``; each object a body and a geom ``object:<id>`` (a cylinder for a disc, a box for a
box object; a free joint ``object:<id>``, a weld ``grasp:<id>`` to the wrist); each obstacle a
geom ``obstacle:<id>``; the arm's parts ``arm:...``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple
from xml.sax.saxutils import quoteattr

# The colours of ``msmcts render`` (the first ten; then golden-angle hues).
_PALETTE = [
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
]

#: Collision groups (MuJoCo's contype / conaffinity bits): the floor and the obstacles collide
#: with everything; the walls and the ceiling with the objects at rest only; the objects at rest
#: with everything; the arm (and the object it handles) with the floor, the obstacles and the
#: objects at rest, not with the walls, whose crossing the runner measures instead
#: (docs/MODEL.md, *Simulation*).
WORLD_BITS = (1, 1)
WALL_BITS = (4, 4)
OBJECT_BITS = (5, 5)
ARM_BITS = (2, 1)


def colour(i: int) -> Tuple[float, float, float]:
    """The RGB colour (0..1) of object ``i``, as ``msmcts render`` draws it."""
    if i < len(_PALETTE):
        h = _PALETTE[i]
        return tuple(int(h[k : k + 2], 16) / 255.0 for k in (1, 3, 5))  # type: ignore[return-value]
    hue = (i * 137.507764) % 360.0
    return _hsl(hue / 360.0, 0.65, 0.45)


def _hsl(h: float, s: float, l: float) -> Tuple[float, float, float]:
    import colorsys

    r, g, b = colorsys.hls_to_rgb(h, l, s)
    return (r, g, b)


def load_json(arg: str, value: Any) -> Dict[str, Any]:
    """A dict argument as is, or the JSON file a ``str`` / ``os.PathLike`` names."""
    if isinstance(value, (str, os.PathLike)):
        path = os.fspath(value)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise ValueError(f"{path}: cannot read the file: {e.strerror or e}") from None
        try:
            loaded = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: malformed JSON: {e}") from None
        if not isinstance(loaded, dict):
            raise ValueError(f"{path}: the {arg} must be a JSON object")
        return loaded
    if isinstance(value, dict):
        return value
    raise TypeError(f"{arg}: expected a dict or a path, got {type(value).__name__}")


@dataclass
class Obstacle:
    id: str
    shape: str
    center: Tuple[float, float]
    radius: float = 0.0
    half_extents: Tuple[float, float] = (0.0, 0.0)
    angle: float = 0.0


def same_angle_error(a: float, b: float, half: Tuple[float, float]) -> float:
    """How far apart two angles of a box are (radians), modulo its symmetry: ``pi``, or ``pi/2``
    for a square box (docs/MODEL.md, *Movable boxes*)."""
    period = math.pi / 2 if abs(half[0] - half[1]) <= 1e-9 else math.pi
    d = math.fmod(a - b, period)
    if d < 0:
        d += period
    return min(d, period - d)


def nearest_turn(delta: float, half: Tuple[float, float]) -> float:
    """The smallest turn equal to ``delta`` modulo the box's symmetry (in ``(-period/2,
    period/2]``)."""
    period = math.pi / 2 if abs(half[0] - half[1]) <= 1e-9 else math.pi
    d = math.fmod(delta, period)
    if d > period / 2:
        d -= period
    elif d <= -period / 2:
        d += period
    return d


@dataclass
class World:
    """The geometry of an instance in scene units, with the sizes the simulation derives."""

    width: float
    depth: float
    home: Tuple[float, float]
    path_width: float
    ids: List[str]
    radii: List[float]
    starts: List[Tuple[float, float]]
    goals: List[Tuple[float, float]]
    obstacles: List[Obstacle]
    object_height: float
    shelf_height: float
    check_walls: bool
    r_max: float
    # Box objects: half extents (``None`` for a disc) and start and goal angles (0 for discs).
    half_extents: List[Optional[Tuple[float, float]]] = field(default_factory=list)
    start_angles: List[float] = field(default_factory=list)
    goal_angles: List[float] = field(default_factory=list)
    # Derived sizes of the arm.
    sections: int = 0
    section_length: float = 0.0
    max_reach: float = 0.0
    index: Dict[str, int] = field(default_factory=dict)

    @staticmethod
    def from_instance(inst: Dict[str, Any]) -> "World":
        """The world of an instance dict that the core parser accepted."""
        ws, robot = inst["workspace"], inst["robot"]
        base_r = float(inst["object_radius"])
        objs = inst.get("objects", [])
        half_extents: List[Optional[Tuple[float, float]]] = []
        radii = []
        for o in objs:
            if o.get("shape", "disc") == "box":
                a, b = (float(x) for x in o["half_extents"])
                half_extents.append((a, b))
                # A box's radius is its circumradius (a bound, as in the core).
                radii.append(math.hypot(a, b))
            else:
                half_extents.append(None)
                radii.append(float(o.get("radius", base_r)))
        r_max = max(radii) if radii else base_r
        obstacles = []
        for o in inst.get("obstacles", []):
            obstacles.append(
                Obstacle(
                    id=str(o["id"]),
                    shape=o["shape"],
                    center=(float(o["center"][0]), float(o["center"][1])),
                    radius=float(o.get("radius", 0.0) or 0.0),
                    half_extents=tuple(o.get("half_extents", (0.0, 0.0))),  # type: ignore[arg-type]
                    angle=float(o.get("angle", 0.0) or 0.0),
                )
            )
        w = World(
            width=float(ws["width"]),
            depth=float(ws["depth"]),
            home=(float(robot["home"][0]), float(robot["home"][1])),
            path_width=float(robot["path_width"]),
            ids=[str(o["id"]) for o in objs],
            radii=radii,
            starts=[(float(o["start"][0]), float(o["start"][1])) for o in objs],
            goals=[(float(o["goal"][0]), float(o["goal"][1])) for o in objs],
            obstacles=obstacles,
            object_height=float(inst.get("object_height", 3.0 * r_max)),
            shelf_height=float(inst.get("shelf_height", 5.0 * r_max)),
            check_walls=bool(inst.get("check_walls", False)),
            r_max=r_max,
            half_extents=half_extents,
            start_angles=[float(o.get("start_angle", 0.0) or 0.0) for o in objs],
            goal_angles=[float(o.get("goal_angle", 0.0) or 0.0) for o in objs],
        )
        w.index = {k: i for i, k in enumerate(w.ids)}
        hx, hy = w.home
        corners = [(0.0, 0.0), (w.width, 0.0), (0.0, w.depth), (w.width, w.depth)]
        w.max_reach = max(math.hypot(x - hx, y - hy) for x, y in corners) + r_max
        # Telescoping sections, each half the path width long (at least), that retract into
        # the base: the arm at reach 0 ends r_max + one section behind the home.
        w.section_length = 0.5 * w.path_width
        w.sections = max(1, math.ceil(w.max_reach / w.section_length))
        w.section_length = w.max_reach / w.sections
        return w

    # Heights of the arm: between 0.3 and 0.7 of the object height.
    @property
    def arm_z(self) -> float:
        return 0.5 * self.object_height

    @property
    def arm_half_height(self) -> float:
        return 0.2 * self.object_height

    @property
    def base_radius(self) -> float:
        return 0.8 * min(abs(self.home[1]), 0.5 * self.path_width)

    def is_box(self, i: int) -> bool:
        return self.half_extents[i] is not None

    def corners(self, i: int, centre: Tuple[float, float], angle: float) -> List[Tuple[float, float]]:
        """The four corners of box ``i`` at a pose (scene units)."""
        a, b = self.half_extents[i]  # type: ignore[misc]
        c, s = math.cos(angle), math.sin(angle)
        x, y = centre
        return [(x + c * sa * a - s * sb * b, y + s * sa * a + c * sb * b) for sa, sb in ((1, 1), (-1, 1), (-1, -1), (1, -1))]

    @property
    def finger_range(self) -> Tuple[float, float]:
        """The fingers' extent along the arm, relative to the grip point (the held object's
        centre): from behind the largest object to half the smallest radius (or smallest half
        extent of a box) in front."""
        inner = [min(h) if h is not None else r for r, h in zip(self.radii, self.half_extents)]
        r_min = min(inner) if inner else self.r_max
        return (-self.r_max, 0.5 * r_min)

    @property
    def finger_thickness(self) -> float:
        return 0.1 * self.path_width


def _f(x: float) -> str:
    return f"{x:.6g}"


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def scene_xml_of(w: World, unit: float) -> str:
    """The MJCF of world ``w`` with one scene unit = ``unit`` metres."""
    u = unit
    W, D, H = w.width * u, w.depth * u, w.shelf_height * u
    t = 0.5 * w.r_max * u  # wall, floor and ceiling thickness
    hx, hy = w.home[0] * u, w.home[1] * u
    oh = w.object_height * u
    pw = w.path_width * u
    az, ah = w.arm_z * u, w.arm_half_height * u
    contype = lambda bits: f'contype="{bits[0]}" conaffinity="{bits[1]}"'  # noqa: E731
    world_c, arm_c = contype(WORLD_BITS), contype(ARM_BITS)
    wall_c, object_c = contype(WALL_BITS), contype(OBJECT_BITS)
    out: List[str] = []
    add = out.append
    add('<mujoco model="msmcts shelf">')
    add('  <compiler angle="radian" autolimits="true"/>')
    add(
        '  <option timestep="0.002" integrator="implicitfast"'
        '/>'
    )
    add('  <visual><global offwidth="1920" offheight="1080"/><quality shadowsize="2048"/></visual>')
    add("  <default>")
    add('    <geom friction="0.8 0.01 0.001" solref="0.004 1" solimp="0.95 0.99 0.0005"/>')
    add("  </default>")
    add("  <asset>")
    add(
        '    <texture name="grid" type="2d" builtin="checker" rgb1=".93 .91 .86" '
        'rgb2=".88 .86 .80" width="256" height="256"/>'
    )
    add('    <material name="floor" texture="grid" texrepeat="8 8"/>')
    add(
        '    <texture name="sky" type="skybox" builtin="gradient" rgb1=".85 .88 .92" rgb2=".55 .6 .68" '
        'width="64" height="64"/>'
    )
    add("  </asset>")
    add("  <worldbody>")
    add('    <light name="top" pos="%s" dir="0 0.3 -1" diffuse=".8 .8 .8"/>' % _v(W / 2, D / 3, 3 * H + D))
    add('    <light name="front" pos="%s" dir="0 1 -0.6" diffuse=".4 .4 .4"/>' % _v(W / 2, hy - D, H + D / 2))
    add('    <body name="shelf:centre" pos="%s"/>' % _v(W / 2, 0.45 * D, 0.0))
    add(
        '    <camera name="front" mode="targetbody" target="shelf:centre" pos="%s" fovy="45"/>'
        % _v(W / 2, hy - 0.9 * D, H + 0.9 * D)
    )
    add(
        '    <camera name="top" pos="%s" xyaxes="1 0 0 0 1 0" fovy="50"/>'
        % _v(W / 2, (D + hy) / 2, 1.25 * max(W, D - hy) + H)
    )
    add(
        '    <geom name="floor" type="plane" pos="%s" size="%s" material="floor" %s/>'
        % (_v(W / 2, D / 2, 0.0), _v(W / 2 + t, D / 2 + t, 0.1), world_c)
    )
    wall_rgba = 'rgba=".72 .62 .48 0.35"'
    add(
        '    <geom name="wall:left" type="box" pos="%s" size="%s" %s %s/>'
        % (_v(-t / 2, (D + t) / 2, H / 2), _v(t / 2, (D + t) / 2, H / 2), wall_rgba, wall_c)
    )
    add(
        '    <geom name="wall:right" type="box" pos="%s" size="%s" %s %s/>'
        % (_v(W + t / 2, (D + t) / 2, H / 2), _v(t / 2, (D + t) / 2, H / 2), wall_rgba, wall_c)
    )
    add(
        '    <geom name="wall:back" type="box" pos="%s" size="%s" %s %s/>'
        % (_v(W / 2, D + t / 2, H / 2), _v(W / 2 + t, t / 2, H / 2), wall_rgba, wall_c)
    )
    add(
        '    <geom name="ceiling" type="box" pos="%s" size="%s" rgba=".72 .62 .48 0.12" %s/>'
        % (_v(W / 2, (D + t) / 2, H + t / 2), _v(W / 2 + t, (D + t) / 2, t / 2), wall_c)
    )
    # The robot's table outside the open front, its top level with the shelf's floor (drawn only:
    # the floor is a plane, which also holds whatever stands in front of the shelf).
    tx0, tx1 = min(0.0, hx - pw), max(W, hx + pw)
    ty0 = min(hy - 2 * pw, hy - 2 * w.r_max * u)
    add(
        '    <geom name="table" type="box" pos="%s" size="%s" rgba=".45 .45 .5 1" %s/>'
        % (
            _v((tx0 + tx1) / 2, ty0 / 2, -t / 2 - 1e-4),
            _v((tx1 - tx0) / 2, -ty0 / 2, t / 2),
            'contype="0" conaffinity="0"',
        )
    )
    for ob in w.obstacles:
        cx, cy = ob.center[0] * u, ob.center[1] * u
        name = quoteattr(f"obstacle:{ob.id}")
        if ob.shape == "disc":
            add(
                '    <geom name=%s type="cylinder" pos="%s" size="%s" rgba=".55 .55 .55 1" %s/>'
                % (name, _v(cx, cy, H / 2), _v(ob.radius * u, H / 2), world_c)
            )
        else:
            ex, ey = ob.half_extents
            add(
                '    <geom name=%s type="box" pos="%s" euler="0 0 %s" size="%s" '
                'rgba=".55 .55 .55 1" %s/>'
                % (name, _v(cx, cy, H / 2), _f(ob.angle), _v(ex * u, ey * u, H / 2), world_c)
            )
    for i, oid in enumerate(w.ids):
        x, y = w.starts[i][0] * u, w.starts[i][1] * u
        r = w.radii[i] * u
        name = quoteattr(f"object:{oid}")
        rgb = colour(i)
        half = w.half_extents[i]
        if half is None:
            add('    <body name=%s pos="%s">' % (name, _v(x, y, oh / 2)))
        else:
            add(
                '    <body name=%s pos="%s" euler="0 0 %s">'
                % (name, _v(x, y, oh / 2), _f(w.start_angles[i]))
            )
        add("      <freejoint name=%s/>" % name)
        if half is None:
            add(
                '      <geom name=%s type="cylinder" size="%s" density="1000" rgba="%s 1" %s/>'
                % (name, _v(r, oh / 2), _v(*rgb), object_c)
            )
        else:
            add(
                '      <geom name=%s type="box" size="%s" density="1000" rgba="%s 1" %s/>'
                % (name, _v(half[0] * u, half[1] * u, oh / 2), _v(*rgb), object_c)
            )
        add("    </body>")
    # The marker of the current action's object (a mocap body, no contacts).
    add('    <body name="marker" mocap="true" pos="%s">' % _v(hx, hy, -1.0))
    add(
        '      <geom name="marker" type="sphere" size="%s" rgba="1 0.85 0 1" contype="0" '
        'conaffinity="0"/>' % _f(0.35 * w.r_max * u)
    )
    add("    </body>")
    # The arm: a base post at the home with a yaw hinge, a small lift slide, telescoping
    # sections on slides along the arm, a hand with a wrist hinge and two fingers.
    rb = w.base_radius * u
    post_h = max(az - ah, 1e-3)
    add('    <body name="arm:base" pos="%s" gravcomp="1">' % _v(hx, hy, 0.0))
    add(
        '      <geom name="arm:post" type="cylinder" pos="%s" size="%s" rgba=".25 .25 .3 1" '
        'density="500" %s/>' % (_v(0, 0, post_h / 2), _v(rb, post_h / 2), arm_c)
    )
    add('      <joint name="arm:yaw" type="hinge" axis="0 0 1" armature="1" damping="0"/>')
    add('      <body name="arm:lift" gravcomp="1">')
    add('        <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>')
    add(
        '        <joint name="arm:lift" type="slide" axis="0 0 1" range="%s" armature="1"/>'
        % _v(-0.05 * w.r_max * u, 0.3 * w.r_max * u)
    )
    ls = w.section_length * u
    back = w.r_max * u
    step = w.max_reach * u / w.sections
    indent = "        "
    for k in range(1, w.sections + 1):
        shade = 0.55 + 0.3 * (k % 2)
        add(indent + '<body name="arm:section%d" gravcomp="1">' % k)
        add(
            indent
            + '  <joint name="arm:extend%d" type="slide" axis="1 0 0" range="%s" armature="1"/>'
            % (k, _v(-0.01 * step, 1.01 * step))
        )
        add(
            indent
            + '  <geom name="arm:section%d" type="box" pos="%s" size="%s" rgba="%s 1" '
            'density="300" %s/>'
            % (
                k,
                _v(-back - ls / 2, 0, az),
                # Nested like a telescope: each section a little slimmer than the one before.
                _v(ls / 2, 0.49 * pw * (1 - 0.04 * (k - 1) / w.sections), ah * (1 - 0.15 * (k - 1) / w.sections)),
                _v(shade, shade, shade + 0.05),
                arm_c,
            )
        )
        indent += "  "
    f0, f1 = w.finger_range
    ft = w.finger_thickness * u
    add(indent + '<body name="arm:hand" gravcomp="1">')
    for side, sign in (("left", 1.0), ("right", -1.0)):
        add(
            indent
            + '  <geom name="arm:finger_%s" type="box" pos="%s" size="%s" rgba=".2 .2 .25 1" '
            'density="300" %s/>'
            % (
                side,
                _v((f0 + f1) / 2 * u, sign * (0.49 * pw - ft / 2), az),
                _v((f1 - f0) / 2 * u, ft / 2, ah),
                arm_c,
            )
        )
    add(indent + '  <site name="arm:grip" pos="%s" size="%s" rgba="1 1 1 0"/>' % (_v(0, 0, oh / 2), _f(0.1 * w.r_max * u)))
    # The wrist: a yaw hinge at the grip point that carries the held object (the weld's body),
    # not the fingers, so that a turn of the wrist at reach 0 sets a box to its angle while
    # the arm keeps its width (the plane model's arm of width w). No collision geometry.
    add(indent + '  <body name="arm:wrist" gravcomp="1">')
    add(indent + '    <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>')
    add(indent + '    <joint name="arm:wrist" type="hinge" axis="0 0 1" armature="0.1"/>')
    add(indent + "  </body>")
    add(indent + "</body>")
    for k in range(w.sections, 0, -1):
        indent = indent[:-2]
        add(indent + "</body>")
    add("      </body>")
    add("    </body>")
    add("  </worldbody>")
    add("  <equality>")
    for oid in w.ids:
        add(
            '    <weld name=%s body1="arm:wrist" body2=%s active="false" solref="0.004 1"/>'
            % (quoteattr(f"grasp:{oid}"), quoteattr(f"object:{oid}"))
        )
    add("  </equality>")
    add("  <actuator>")
    # Position servos with velocity feed-forward (a position and a velocity actuator per joint).
    # The sections' servos act in series: each is K times stiffer than the arm should be.
    kx = 2.0e5
    gains = [("arm:yaw", 8000.0, 600.0), ("arm:lift", kx, 1500.0), ("arm:wrist", 200.0, 20.0)]
    gains += [(f"arm:extend{k}", kx, 1500.0) for k in range(1, w.sections + 1)]
    for joint, kp, kv in gains:
        add('    <position name="%s:p" joint="%s" kp="%s"/>' % (joint, joint, _f(kp)))
    for joint, kp, kv in gains:
        add('    <velocity name="%s:v" joint="%s" kv="%s"/>' % (joint, joint, _f(kv)))
    add("  </actuator>")
    add("</mujoco>")
    return "\n".join(out) + "\n"
