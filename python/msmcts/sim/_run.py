"""Running a plan in MuJoCo: the controller, the grasp, the report and the video."""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ._world import (
    ARM_BITS,
    OBJECT_BITS,
    World,
    load_json,
    nearest_turn,
    same_angle_error,
    scene_xml_of,
)

INSTALL_HINT = 'the simulation needs the sim extra: pip install "msmcts[sim]"'

#: Defaults of docs/MODEL.md, *Simulation*.
DEFAULT_UNIT = 0.05
CONTACT_DEPTH = 0.02  # scene units
CONTACT_FORCE = 0.5  # newtons: a push, however shallow
DISTURB_DISTANCE = 0.01  # scene units
DISTURB_ANGLE = 0.01  # radians
FINAL_TOLERANCE = 0.01  # scene units
FINAL_ANGLE_TOLERANCE = 0.01  # radians (boxes)
LINEAR_SPEED = 0.5  # m/s
ANGULAR_SPEED = 1.0  # rad/s
SETTLE_S = 0.5
DWELL_S = 0.15
CAMERAS = ("front", "top")


def _import_mujoco():
    try:
        import mujoco  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:  # pragma: no cover - exercised without the extra
        raise ImportError(f"{INSTALL_HINT} ({e})") from None
    return mujoco


@dataclass
class Segment:
    """One motion of the arm: joint targets from ``q0`` to ``q1`` (yaw rad, reach and lift in
    scene units, wrist rad) over ``duration`` seconds along a smooth (cubic) profile, then an
    ``event``."""

    q0: Tuple[float, float, float, float]
    q1: Tuple[float, float, float, float]
    duration: float
    phase: str
    event: Optional[str] = None


def _profile(tau: float) -> Tuple[float, float]:
    """Smoothstep position and its derivative (per unit time fraction)."""
    tau = min(max(tau, 0.0), 1.0)
    return 3 * tau * tau - 2 * tau**3, 6 * tau * (1 - tau)


def wrist_turn(w: World, k: int, frm, to, from_angle: float, to_angle: float, rho: float) -> float:
    """The wrist's turn (radians) in the action's turn: for a box at reach 0 (outside the shelf)
    the smallest turn that brings it from the angle the rigid grasp gives it (``from_angle``
    plus the arm's turn) to ``to_angle``, modulo its symmetry; 0 at a reach above 0 (the grasp
    is rigid there) and for a disc."""
    if not w.is_box(k) or rho > 0.0:
        return 0.0
    hx, hy = w.home
    th_f = math.atan2(frm[1] - hy, frm[0] - hx)
    th_t = math.atan2(to[1] - hy, to[0] - hx)
    return nearest_turn(to_angle - (from_angle + th_t - th_f), w.half_extents[k])  # type: ignore[arg-type]


def _segments(
    w: World, k: int, frm, to, rho: float, yaw0: float, unit: float, wrist: float = 0.0
) -> List[Segment]:
    """The motion of one action (docs/MODEL.md, *Simulation*): turn at home towards ``frm``, in along
    ``u_f``, grasp, lift, retract to ``rho``, turn (the wrist by ``wrist`` with it), extend to
    ``to``, lower, release, return (the wrist back to 0)."""
    hx, hy = w.home
    r = w.radii[k]
    th_f = math.atan2(frm[1] - hy, frm[0] - hx)
    th_t = math.atan2(to[1] - hy, to[0] - hx)
    d_f = math.hypot(frm[0] - hx, frm[1] - hy)
    d_t = math.hypot(to[0] - hx, to[1] - hy)
    lift = 0.1 * r
    v = LINEAR_SPEED / unit  # scene units per second

    def lin(a: float, b: float) -> float:
        return 1.5 * abs(b - a) / v + 0.05

    def rot(a: float, b: float, reach: float) -> float:
        omega = min(ANGULAR_SPEED, LINEAR_SPEED / max((reach + r) * unit, 1e-9))
        return 1.5 * abs(b - a) / omega + 0.05

    turn = rot(th_f, th_t, rho)
    if wrist:
        turn = max(turn, 1.5 * abs(wrist) / ANGULAR_SPEED + 0.05)
    x = wrist
    segs = [
        Segment((yaw0, 0, 0, 0), (th_f, 0, 0, 0), rot(yaw0, th_f, 0), "turn-home"),
        Segment((th_f, 0, 0, 0), (th_f, d_f, 0, 0), lin(0, d_f), "in"),
        Segment((th_f, d_f, 0, 0), (th_f, d_f, 0, 0), DWELL_S, "grasp", "grasp"),
        Segment((th_f, d_f, 0, 0), (th_f, d_f, lift, 0), lin(0, lift), "lift"),
        Segment((th_f, d_f, lift, 0), (th_f, rho, lift, 0), lin(d_f, rho), "retract"),
        Segment((th_f, rho, lift, 0), (th_t, rho, lift, x), turn, "turn"),
        Segment((th_t, rho, lift, x), (th_t, d_t, lift, x), lin(rho, d_t), "extend"),
        Segment((th_t, d_t, lift, x), (th_t, d_t, lift, x), DWELL_S, "settle"),
        Segment((th_t, d_t, lift, x), (th_t, d_t, 0, x), lin(0, lift), "lower"),
        Segment((th_t, d_t, 0, x), (th_t, d_t, 0, x), DWELL_S, "release", "release"),
        Segment((th_t, d_t, 0, x), (th_t, 0, 0, 0), lin(d_t, 0), "return"),
    ]
    return segs


def _wall_depths(pts, width: float, depth: float):
    """How far a convex polygon (scene units) reaches into the left, right and back walls, its
    part in front of the opening (y < 0) left out: ``(wall, depth)`` pairs (empty when it is
    all in front)."""
    xs, ys = [], []
    n = len(pts)
    for k in range(n):
        (ax, ay), (bx, by) = pts[k], pts[(k + 1) % n]
        if ay >= 0:
            xs.append(ax)
            ys.append(ay)
        if (ay < 0) != (by < 0):
            t = ay / (ay - by)
            xs.append(ax + (bx - ax) * t)
    if not xs:
        return []
    return [
        ("wall:left", -min(xs)),
        ("wall:right", max(xs) - width),
        ("wall:back", max(ys, default=0.0) - depth),
    ]


class _Sim:
    """A model of the world and the helpers the runner needs."""

    def __init__(self, w: World, unit: float):
        mujoco = _import_mujoco()
        import numpy as np

        self.mj = mujoco
        self.np = np
        self.w = w
        self.unit = unit
        self.model = mujoco.MjModel.from_xml_string(scene_xml_of(w, unit))
        self.data = mujoco.MjData(self.model)
        m = self.model
        name = lambda kind, n: mujoco.mj_name2id(m, kind, n)  # noqa: E731
        G, B, J, E = (
            mujoco.mjtObj.mjOBJ_GEOM,
            mujoco.mjtObj.mjOBJ_BODY,
            mujoco.mjtObj.mjOBJ_JOINT,
            mujoco.mjtObj.mjOBJ_EQUALITY,
        )
        self.obj_geom = [name(G, f"object:{i}") for i in w.ids]
        self.obj_body = [name(B, f"object:{i}") for i in w.ids]
        self.obj_qadr = [m.jnt_qposadr[name(J, f"object:{i}")] for i in w.ids]
        self.weld = [name(E, f"grasp:{i}") for i in w.ids]
        # The body the held object is welded to: the wrist, at the grip point.
        self.hand = name(B, "arm:wrist")
        self.grip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "arm:grip")
        self.marker = m.body_mocapid[name(B, "marker")]
        # Geom kinds: 0 other (floor, table), 1 arm, 2 object, 3 obstacle, 4 wall or ceiling.
        kind = np.zeros(m.ngeom, dtype=np.int8)
        label = []
        for g in range(m.ngeom):
            n = mujoco.mj_id2name(m, G, g) or ""
            label.append(n)
            if n.startswith("arm:"):
                kind[g] = 1
            elif n.startswith("object:"):
                kind[g] = 2
            elif n.startswith("obstacle:"):
                kind[g] = 3
            elif n.startswith("wall:") or n == "ceiling":
                kind[g] = 4
        self.kind = kind
        self.label = label
        self.obj_of_geom = {g: i for i, g in enumerate(self.obj_geom)}
        # Actuators: position then velocity, per joint in this order.
        self.joints = ["arm:yaw", "arm:lift", "arm:wrist"] + [
            f"arm:extend{k}" for k in range(1, w.sections + 1)
        ]
        self.nj = len(self.joints)
        self.jq = [m.jnt_qposadr[name(J, j)] for j in self.joints]
        # The sections' slides are consecutive in qpos (a chain of bodies).
        self.ext0 = self.jq[3]
        assert self.jq[3:] == list(range(self.ext0, self.ext0 + w.sections))
        # No part of the arm within this distance of the home can reach a wall.
        hx, hy = w.home
        self.wall_clearance = min(hx, w.width - hx, w.depth - hy)

    def wall_hits(self, handled: int, threshold: float):
        """Where the arm and the handled object reach into the left, right and back walls by
        more than ``threshold`` (scene units) now: a list of ``(part, wall, depth)``. The arm's
        footprint is one rectangle along its direction (its sections and fingers share the yaw;
        the wrist is held at 0), from the back of the retracted sections to the fingertips,
        ``0.98 w`` wide; its part in front of the opening (y < 0) never counts. The ceiling is
        checked against the handled object (the arm is lower)."""
        w, q = self.w, self.data.qpos
        hx, hy = w.home
        s = float(q[self.ext0 : self.ext0 + w.sections].sum()) / self.unit
        front = s + w.finger_range[1]
        half = 0.49 * w.path_width
        out = []
        if math.hypot(front, half) > self.wall_clearance:
            yaw = float(q[self.jq[0]])
            c, sn = math.cos(yaw), math.sin(yaw)
            back = -(w.r_max + w.section_length)
            pts = []
            for along, side in ((back, -half), (front, -half), (front, half), (back, half)):
                pts.append((hx + along * c - side * sn, hy + along * sn + side * c))
            for wall, depth in _wall_depths(pts, w.width, w.depth):
                if depth > threshold:
                    out.append(("arm", wall, depth))
        if handled >= 0:
            name = self.label[self.obj_geom[handled]]
            if w.is_box(handled):
                pts = w.corners(handled, self.centre(handled), self.yaw(handled))
                for wall, depth in _wall_depths(pts, w.width, w.depth):
                    if depth > threshold:
                        out.append((name, wall, depth))
            else:
                r = w.radii[handled]
                x, y = self.centre(handled)
                if y + r > 0:
                    chord = r if y >= 0 else math.sqrt(max(0.0, r * r - y * y))
                    for wall, depth in (
                        ("wall:left", chord - x),
                        ("wall:right", x + chord - w.width),
                        ("wall:back", y + r - w.depth),
                    ):
                        if depth > threshold:
                            out.append((name, wall, depth))
            # A lifted object under a low ceiling (the arm stays at 0.7 of the object height).
            top = self.data.xpos[self.obj_body[handled]][2] / self.unit + 0.5 * w.object_height
            if top - w.shelf_height > threshold:
                out.append((name, "ceiling", top - w.shelf_height))
        return out

    def set_targets(self, yaw, reach, lift, dyaw, dreach, dlift, wrist=0.0, dwrist=0.0):
        ctrl = self.data.ctrl
        K = self.w.sections
        u = self.unit
        s, ds = reach * u / K, dreach * u / K
        nj = self.nj
        ctrl[0], ctrl[nj + 0] = yaw, dyaw
        ctrl[1], ctrl[nj + 1] = lift * u, dlift * u
        ctrl[2], ctrl[nj + 2] = wrist, dwrist
        ctrl[3:nj] = s
        ctrl[nj + 3 : 2 * nj] = ds

    def set_arm(self, yaw, reach, lift):
        """Puts the arm's joints at a pose at once (the start)."""
        q = self.data.qpos
        q[self.jq[0]] = yaw
        q[self.jq[1]] = lift * self.unit
        for a in self.jq[3:]:
            q[a] = reach * self.unit / self.w.sections
        self.set_targets(yaw, reach, lift, 0, 0, 0)

    def centre(self, i):
        """Object ``i``'s centre in scene units (x, y)."""
        a = self.obj_qadr[i]
        q = self.data.qpos
        return (q[a] / self.unit, q[a + 1] / self.unit)

    def yaw(self, i):
        """Object ``i``'s angle about the vertical (radians)."""
        xm = self.data.xmat[self.obj_body[i]]
        return math.atan2(xm[3], xm[0])

    def tilt(self, i):
        xm = self.data.xmat[self.obj_body[i]]
        return math.acos(max(-1.0, min(1.0, xm[8])))

    def grip_xy(self):
        p = self.data.site_xpos[self.grip]
        return (p[0] / self.unit, p[1] / self.unit)

    def set_group(self, i, bits):
        g = self.obj_geom[i]
        self.model.geom_contype[g], self.model.geom_conaffinity[g] = bits

    def weld_on(self, i):
        mj, np = self.mj, self.np
        m, d = self.model, self.data
        e = self.weld[i]
        b1, b2 = self.hand, self.obj_body[i]
        # The object's pose in the hand's frame, now.
        r1 = d.xmat[b1].reshape(3, 3)
        rel = r1.T @ (d.xpos[b2] - d.xpos[b1])
        q1inv = np.zeros(4)
        mj.mju_negQuat(q1inv, d.xquat[b1])
        qrel = np.zeros(4)
        mj.mju_mulQuat(qrel, q1inv, d.xquat[b2])
        m.eq_data[e][0:3] = 0.0
        m.eq_data[e][3:6] = rel
        m.eq_data[e][6:10] = qrel
        m.eq_data[e][10] = 1.0
        d.eq_active[e] = 1

    def weld_off(self, i):
        self.data.eq_active[self.weld[i]] = 0


def _check_positive(name: str, value, kind=float):
    try:
        ok = value is not None and not isinstance(value, bool) and float(value) > 0
        ok = ok and math.isfinite(float(value))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{name}: must be a positive number, got {value!r}")
    return kind(value)


def _check_video(video) -> Optional[str]:
    if video is None:
        return None
    path = os.fspath(video)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".mp4", ".gif"):
        raise ValueError(f"video: {path}: the suffix must be .mp4 or .gif, got {ext or 'none'!r}")
    if ext == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ValueError(
                f"video: {path}: MP4 needs imageio-ffmpeg (pip install imageio-ffmpeg, or write "
                "a .gif)"
            ) from None
    return path


def _prepare(instance, plan, check_walls):
    """Checks the instance and the plan with the core (bad input is ``ValueError``; an invalid
    plan is reported, not refused, unless it names an unknown object)."""
    from .. import InvalidPlan, render_svg, validate

    inst = load_json("instance", instance)
    pl = load_json("plan", plan)
    render_svg(inst)  # the instance's bad input, as for validate
    violation = None
    try:
        validate(inst, pl, check_walls=check_walls)
    except InvalidPlan as e:
        if e.rule == "unknown-object":
            raise ValueError(f"plan: {e.message}") from None
        violation = {"step": e.step, "rule": e.rule, "message": e.message}
    if check_walls is not None:
        inst = dict(inst, check_walls=bool(check_walls))
    return inst, pl, violation


def run(
    instance,
    plan,
    *,
    unit: float = DEFAULT_UNIT,
    clearance: Optional[float] = None,
    full_retrieval: bool = False,
    check_walls: Optional[bool] = None,
    video=None,
    fps: int = 30,
    size: Sequence[int] = (640, 480),
    camera: str = "front",
    progress: bool = True,
    contact_depth: float = CONTACT_DEPTH,
    contact_force: float = CONTACT_FORCE,
    stop_after: Optional[Tuple[int, str]] = None,
    _frame: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]:
    """Simulates ``plan`` on ``instance`` in MuJoCo and returns the report (docs/MODEL.md, *Simulation*).

    ``instance`` and ``plan`` are dicts in the JSON formats of the command line or paths to such
    files. ``unit`` is the length of one scene unit in metres; ``clearance`` (scene units,
    default ``0.05 r`` of the moved object) is taken off each action's ``retrieval_reach``;
    ``full_retrieval`` turns every action at the home; ``check_walls`` (``None``: the instance's
    value) makes wall contacts count as failures; ``video`` an ``.mp4`` or ``.gif`` path;
    ``fps``, ``size`` (width, height) and ``camera`` (``"front"`` or ``"top"``) for it;
    ``progress`` a tqdm progress bar on stderr.

    Raises ``ValueError`` for bad input and ``ImportError`` without the ``sim`` extra.
    """
    unit = _check_positive("unit", unit)
    fps = _check_positive("fps", fps, int)
    if isinstance(fps, bool) or int(fps) != fps:
        raise ValueError(f"fps: must be a positive integer, got {fps!r}")
    try:
        width, height = (int(size[0]), int(size[1]))
        if len(size) != 2:
            raise ValueError
    except (TypeError, ValueError, IndexError):
        raise ValueError(f"size: expected (width, height), got {size!r}") from None
    if width <= 0 or height <= 0:
        raise ValueError(f"size: both components must be positive, got {width}x{height}")
    if camera not in CAMERAS:
        raise ValueError(f"camera: unknown camera {camera!r} (known: {', '.join(CAMERAS)})")
    if clearance is not None:
        clearance = float(clearance)
        if not (clearance >= 0 and math.isfinite(clearance)):
            raise ValueError(f"clearance: must be a non-negative number, got {clearance!r}")
    contact_depth = _check_positive("contact_depth", contact_depth)
    contact_force = _check_positive("contact_force", contact_force)
    video = _check_video(video)
    inst, pl, violation = _prepare(instance, plan, check_walls)
    mujoco = _import_mujoco()
    import numpy as np

    w = World.from_instance(inst)
    sim = _Sim(w, unit)
    m, d = sim.model, sim.data
    actions = pl.get("actions", [])
    t_wall0 = time.perf_counter()
    t_cpu0 = time.process_time()

    # The whole motion, planned ahead (so the progress bar knows its length).
    yaw = math.pi / 2
    motions = []
    for a in actions:
        k = w.index[a["object"]]
        frm, to = tuple(map(float, a["from"])), tuple(map(float, a["to"]))
        reach = a.get("retrieval_reach")
        if full_retrieval or reach is None:
            rho = 0.0
        else:
            c = 0.05 * w.radii[k] if clearance is None else clearance
            rho = max(0.0, float(reach) - c)
        wrist = wrist_turn(
            w, k, frm, to, float(a.get("from_angle", 0.0)), float(a.get("to_angle", 0.0)), rho
        )
        segs = _segments(w, k, frm, to, rho, yaw, unit, wrist)
        yaw = segs[-1].q1[0]
        motions.append((k, frm, to, rho, segs))
    dt = m.opt.timestep
    total_s = SETTLE_S * 2 + sum(s.duration for *_, segs in motions for s in segs)
    total_steps = int(math.ceil(total_s / dt))

    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=total_steps, unit="step", desc="simulating", leave=False)
        except ImportError:  # pragma: no cover
            bar = None

    renderer = None
    frames: List[Any] = []
    if _frame is not None:
        try:
            snap = mujoco.Renderer(m, height=height, width=width)
        except Exception as e:  # noqa: BLE001
            raise RuntimeError(
                f"cannot render offscreen ({e}); on a headless machine set MUJOCO_GL=egl or "
                "MUJOCO_GL=osmesa and install its system package (libegl1 or libosmesa6)"
            ) from None
    writer = None
    if video is not None:
        try:
            renderer = mujoco.Renderer(m, height=height, width=width)
        except Exception as e:  # noqa: BLE001 - the GL back end's own error types vary
            raise RuntimeError(
                f"cannot render offscreen ({e}); on a headless machine set MUJOCO_GL=egl or "
                "MUJOCO_GL=osmesa and install its system package (libegl1 or libosmesa6)"
            ) from None
        if video.lower().endswith(".mp4"):
            import imageio.v2 as iio

            writer = iio.get_writer(video, fps=fps, macro_block_size=1)
    frame_every = 1.0 / fps
    next_frame = [0.0]
    stepped = [0]
    rendered = [0]

    def capture():
        if renderer is None:
            return
        if d.time + 1e-12 < next_frame[0]:
            return
        next_frame[0] += frame_every
        rendered[0] += 1
        renderer.update_scene(d, camera=camera)
        img = renderer.render().copy()
        if writer is not None:
            writer.append_data(img)
        else:
            frames.append(img)

    kind = sim.kind
    label = sim.label

    # Per-step contact bookkeeping for the current action.
    cur = {"collisions": {}, "walls": {}, "carried": -1, "handled": -1}

    force6 = np.zeros(6)
    # Geoms that count as the arm: its parts, and the handled object (set per action).
    armish = kind == 1
    target = (kind == 2) | (kind == 3)

    def step(n=1):
        for _ in range(n):
            mujoco.mj_step(m, d)
            stepped[0] += 1
            ncon = d.ncon
            if ncon:
                con = d.contact
                pairs = con.geom[:ncon]
                a_arm = armish[pairs[:, 0]]
                b_arm = armish[pairs[:, 1]]
                hits = np.nonzero((a_arm & target[pairs[:, 1]]) | (b_arm & target[pairs[:, 0]]))[0]
                for c in hits:
                    g1, g2 = int(pairs[c, 0]), int(pairs[c, 1])
                    if not armish[g1]:
                        g1, g2 = g2, g1
                    depth = -float(con.dist[c]) / unit
                    mujoco.mj_contactForce(m, d, int(c), force6)
                    if depth > contact_depth or force6[0] > contact_force:
                        key = (label[g1], label[g2])
                        old = cur["collisions"].get(key, (0.0, 0.0))
                        cur["collisions"][key] = (max(old[0], depth), max(old[1], float(force6[0])))
            for part, wall, depth in sim.wall_hits(cur["handled"], contact_depth):
                table = cur["walls"]
                table[(part, wall)] = max(table.get((part, wall), 0.0), depth)
            capture()
        if bar is not None and stepped[0] % 500 < n:
            bar.update(stepped[0] - bar.n)

    # Start: arm home, pointing into the shelf; settle.
    sim.set_arm(math.pi / 2, 0.0, 0.0)
    mujoco.mj_forward(m, d)
    d.mocap_pos[sim.marker] = (w.home[0] * unit, w.home[1] * unit, -1.0)
    step(int(round(SETTLE_S / dt)))
    poses0 = [sim.centre(i) for i in range(len(w.ids))]
    tilts0 = [sim.tilt(i) for i in range(len(w.ids))]

    reports = []
    err_max = 0.0
    stop = None
    for n_action, (k, frm, to, rho, segs) in enumerate(motions):
        cur["collisions"], cur["walls"] = {}, {}
        cur["handled"] = k
        armish[sim.obj_geom[k]] = True
        target[sim.obj_geom[k]] = False
        sim.set_group(k, ARM_BITS)
        before = [sim.centre(i) for i in range(len(w.ids))]
        tilt_before = [sim.tilt(i) for i in range(len(w.ids))]
        yaw_before = [sim.yaw(i) for i in range(len(w.ids))]
        missed = False
        grasped = False
        track = 0.0
        for seg in segs:
            steps = max(1, int(round(seg.duration / dt)))
            q0, q1 = seg.q0, seg.q1
            for i in range(steps):
                tau = (i + 1) / steps
                pos, vel = _profile(tau)
                rate = vel / seg.duration
                q = [a + (b - a) * pos for a, b in zip(q0, q1)]
                dq = [(b - a) * rate for a, b in zip(q0, q1)]
                sim.set_targets(q[0], q[1], q[2], dq[0], dq[1], dq[2], q[3], dq[3])
                step()
                # Tracking: the grip point against the target pose, in the plane.
                gx, gy = sim.grip_xy()
                tx = w.home[0] + q[1] * math.cos(q[0])
                ty = w.home[1] + q[1] * math.sin(q[0])
                track = max(track, math.hypot(gx - tx, gy - ty))
                if grasped:
                    cx, cy = sim.centre(k)
                    d.mocap_pos[sim.marker] = (cx * unit, cy * unit, (w.object_height + 0.5 * w.r_max) * unit)
            if seg.event == "grasp":
                d.mocap_pos[sim.marker] = (
                    frm[0] * unit,
                    frm[1] * unit,
                    (w.object_height + 0.5 * w.r_max) * unit,
                )
                gx, gy = sim.grip_xy()
                cx, cy = sim.centre(k)
                if math.hypot(cx - gx, cy - gy) <= 0.1 * w.radii[k]:
                    sim.weld_on(k)
                    grasped = True
                else:
                    missed = True
            elif seg.event == "release" and grasped:
                sim.weld_off(k)
                grasped = False
            if stop_after is not None and stop_after == (n_action, seg.phase):
                stop = True
                break
        if stop:
            break
        sim.set_group(k, OBJECT_BITS)
        armish[sim.obj_geom[k]] = False
        target[sim.obj_geom[k]] = True
        cur["handled"] = -1
        disturbed = []
        for i in range(len(w.ids)):
            if i == k:
                continue
            (x0, y0), (x1, y1) = before[i], sim.centre(i)
            turned = w.is_box(i) and abs(
                math.remainder(sim.yaw(i) - yaw_before[i], 2 * math.pi)
            ) > DISTURB_ANGLE
            if (
                math.hypot(x1 - x0, y1 - y0) > DISTURB_DISTANCE
                or abs(sim.tilt(i) - tilt_before[i]) > DISTURB_ANGLE
                or turned
            ):
                disturbed.append(w.ids[i])
        reports.append(
            {
                "step": n_action,
                "object": w.ids[k],
                "reach": rho,
                "collisions": [
                    {"pair": list(p), "max_depth": dep, "max_force_n": f}
                    for p, (dep, f) in sorted(cur["collisions"].items())
                ],
                "wall_contacts": [
                    {"pair": list(p), "max_depth": dep} for p, dep in sorted(cur["walls"].items())
                ],
                "disturbed": disturbed,
                "grasp_missed": missed,
                "max_tracking_error": track,
            }
        )
    if not stop:
        d.mocap_pos[sim.marker] = (w.home[0] * unit, w.home[1] * unit, -1.0)
        step(int(round(SETTLE_S / dt)))
    if bar is not None:
        bar.update(max(0, stepped[0] - bar.n))
        bar.close()
    finals = [sim.centre(i) for i in range(len(w.ids))]
    errors = [math.hypot(f[0] - g[0], f[1] - g[1]) for f, g in zip(finals, w.goals)]
    err_max = max(errors, default=0.0)
    angle_errors = {
        w.ids[i]: same_angle_error(sim.yaw(i), w.goal_angles[i], w.half_extents[i])  # type: ignore[arg-type]
        for i in range(len(w.ids))
        if w.is_box(i)
    }
    angle_max = max(angle_errors.values(), default=0.0)
    walls_checked = w.check_walls
    collision_free = all(not r["collisions"] for r in reports)
    ok = (
        collision_free
        and not any(r["disturbed"] or r["grasp_missed"] for r in reports)
        and (not walls_checked or all(not r["wall_contacts"] for r in reports))
        and err_max <= FINAL_TOLERANCE
        and angle_max <= FINAL_ANGLE_TOLERANCE
        and len(reports) == len(actions)
    )
    if writer is not None:
        writer.close()
    elif renderer is not None and video is not None:
        import imageio.v3 as iio3

        iio3.imwrite(video, frames, duration=1000.0 / fps, loop=0)
    if renderer is not None:
        renderer.close()
    if _frame is not None:
        snap.update_scene(d, camera=camera)
        _frame["frame"] = snap.render().copy()
        snap.close()
    wall_time = time.perf_counter() - t_wall0
    cpu_time = time.process_time() - t_cpu0
    del poses0, tilts0
    return {
        "ok": ok,
        "actions": reports,
        "collision_free": collision_free,
        "wall_contacts": sum(len(r["wall_contacts"]) for r in reports),
        "walls_checked": walls_checked,
        "max_final_error": err_max,
        "final_errors": {oid: e for oid, e in zip(w.ids, errors)},
        "max_final_angle_error": angle_max,
        "final_angle_errors": angle_errors,
        "plan_violation": violation,
        "sim_time_s": d.time,
        "wall_time_s": wall_time,
        "cpu_time_s": cpu_time,
        "frames": rendered[0],
        "unit_m": unit,
    }
