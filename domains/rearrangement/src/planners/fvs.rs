//! A constructive planner that reaches the fewest steps its model allows (used by the variant
//! `ms-mcts-fvs`, which falls back to MS-MCTS when it finds nothing).
//!
//! docs/MODEL.md, *Metrics and lower bounds*: objects that move only once must induce an acyclic
//! subgraph of the precedence graph, so some set `F` of objects moves twice (start to a buffer,
//! buffer to goal). This module makes that exact as a schedule of *events*: an object outside `F`
//! has one event `M` (start to goal); an object of `F` has `L` (leave its start for a buffer) and
//! then `A` (arrive at its goal). An object's start must be left before any event whose tunnels or
//! target it is in the way of; an event whose tunnels or target a goal is in the way of must come
//! before that goal is taken. Buffers are assumed to be in nobody's way (they are chosen so). `F`
//! is searched smallest first, starting from the minimum feedback vertex set size; the first `F`
//! whose event graph is acyclic *and* whose schedule finds buffers gives a plan of `n_off + |F|`
//! steps, which meets the tight bound whenever `|F|` equals the minimum feedback vertex set.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::Rng;

use smallvec::SmallVec;

use crate::body::Body;
use crate::bounds::{
    Conflicts, TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, min_feedback_vertex_set, off_goal,
    precedence_graph,
};
use crate::dependency::find_cycle;
use crate::geometry::{BUFFER_TOL, Point, Tunnel};
use crate::plan::Action;
use crate::planners::check::action_ok;
use crate::planners::directions::DirectionIndex;
use crate::planners::ms_mcts::buffers::{BufferParams, candidate_angles, jittered_grid};
use crate::planners::ms_mcts::stage::{goal_angle, start_angle};
use crate::scene::Scene;

/// What an event does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Start to goal, the object's only move.
    Move,
    /// Start to a buffer.
    Leave,
    /// Buffer to goal.
    Arrive,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Event {
    pub(crate) object: usize,
    pub(crate) kind: Kind,
}

/// The event graph for the set `twice` (bit `i` set: object `i` moves twice), as adjacency lists
/// over event indices, or `None` when an object that never moves is in the way of an event.
pub(crate) fn event_graph(c: &Conflicts, twice: u64) -> Option<(Vec<Event>, Vec<Vec<usize>>)> {
    events_or_static(c, twice).ok()
}

/// [`event_graph`], or the object that never moves but is in the way of an event.
#[allow(clippy::type_complexity)]
fn events_or_static(c: &Conflicts, twice: u64) -> Result<(Vec<Event>, Vec<Vec<usize>>), usize> {
    let n = c.off.len();
    let mut events = Vec::new();
    let mut first = vec![usize::MAX; n]; // the event that leaves the start
    let mut last = vec![usize::MAX; n]; // the event that takes the goal
    for i in 0..n {
        if twice >> i & 1 == 1 {
            first[i] = events.len();
            events.push(Event {
                object: i,
                kind: Kind::Leave,
            });
            last[i] = events.len();
            events.push(Event {
                object: i,
                kind: Kind::Arrive,
            });
        } else if c.off[i] {
            first[i] = events.len();
            last[i] = first[i];
            events.push(Event {
                object: i,
                kind: Kind::Move,
            });
        }
    }
    let mut graph = vec![Vec::new(); events.len()];
    for i in 0..n {
        if twice >> i & 1 == 1 {
            graph[first[i]].push(last[i]);
        }
    }
    for (x, e) in events.iter().enumerate() {
        let j = e.object;
        // The fixed positions this event sweeps through: the start tunnel for Move and Leave,
        // the goal tunnel and goal disc for Move and Arrive (buffers are nobody's way).
        let (starts, goals) = c.in_the_way(
            j,
            matches!(e.kind, Kind::Move | Kind::Leave),
            matches!(e.kind, Kind::Move | Kind::Arrive),
        );
        let mut any = starts | goals;
        while any != 0 {
            let i = any.trailing_zeros() as usize;
            any &= any - 1;
            let moves = first[i] != usize::MAX;
            if starts >> i & 1 == 1 {
                if !moves {
                    return Err(i);
                }
                graph[first[i]].push(x);
            }
            if goals >> i & 1 == 1 && moves {
                graph[x].push(last[i]);
            }
        }
    }
    Ok((events, graph))
}

/// A topological order of the event graph: goal-taking events before leaving ones, then the
/// farthest goal first; `None` when the graph has a cycle.
pub(crate) fn schedule(
    scene: &Scene,
    events: &[Event],
    graph: &[Vec<usize>],
    style: Style,
    rng: &mut dyn FnMut() -> u64,
) -> Option<Vec<usize>> {
    let m = events.len();
    let mut indegree = vec![0usize; m];
    for targets in graph {
        for &y in targets {
            indegree[y] += 1;
        }
    }
    // Priority among the events free to go next: by kind (goal-taking events before leaving
    // ones, or the reverse), then the farthest goal first; or a random order.
    let noise: Vec<u64> = match style {
        Style::Random => (0..m).map(|_| rng()).collect(),
        _ => vec![0; m],
    };
    let key = |x: usize| {
        let e = events[x];
        let class = match style {
            Style::LeaveLate => u8::from(e.kind != Kind::Leave),
            Style::LeaveEarly => u8::from(e.kind == Kind::Leave),
            Style::ShortWaits => match e.kind {
                Kind::Arrive => 2,
                Kind::Move => 1,
                Kind::Leave => 0,
            },
            Style::Random => 0,
        };
        (class, noise[x], scene.goals[e.object].y - scene.home.y)
    };
    let mut done = vec![false; m];
    let mut order = Vec::with_capacity(m);
    for _ in 0..m {
        let next = (0..m)
            .filter(|&x| !done[x] && indegree[x] == 0)
            .max_by(|&a, &b| {
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0)
                    .then(ka.1.cmp(&kb.1))
                    .then(ka.2.total_cmp(&kb.2))
                    .then(b.cmp(&a))
            })?;
        done[next] = true;
        order.push(next);
        for &y in &graph[next] {
            indegree[y] -= 1;
        }
    }
    Some(order)
}

/// How [`schedule`] orders the events that are free to go next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Style {
    /// Goals first, buffers as late as possible (short waits, easy to fit).
    LeaveLate,
    /// Buffers as early as possible (other buffers, other detours).
    LeaveEarly,
    /// Arrivals first, then single moves, buffers last: the shortest waits.
    ShortWaits,
    /// A random topological order.
    Random,
}

/// Schedules tried per set of twice-moving objects: the three fixed styles, then random orders.
/// (14 -> 28 took relocation/LB on the hard level from 1.248 to 1.236 for 17.7 -> 23 ms.)
const SCHEDULES: usize = 28;
/// Schedules tried per set at the two-move bound while no plan meets it.
const SCHEDULES_AT_BOUND: usize = 64;

/// The `k`-th schedule tried for a set: each fixed style realised with near buffers and then
/// with deep ones, then random orders, near and deep in turn. (Measured on first plans at
/// density 8, six scenes per count, steps / tight bound: deep buffers alone 1.160 -> 1.113 at
/// 12-32 objects, 1.365 -> 1.249 at 40, 1.533 -> 1.352 at 60, but on the paper's suite a
/// quarter more relocation; both in turn 1.263 at 40 and 1.339 at 60, and on the paper's suite
/// fewer steps at the hard level with 1 % more relocation.)
pub(crate) fn style(k: usize) -> (Style, Prefer) {
    let prefer = if k % 2 == 0 {
        Prefer::Near
    } else {
        Prefer::Deep
    };
    let style = match k / 2 {
        0 => Style::ShortWaits,
        1 => Style::LeaveLate,
        2 => Style::LeaveEarly,
        _ => Style::Random,
    };
    (style, prefer)
}

/// Schedules of fixed style (those [`style`] gives before the random ones): the three styles,
/// each with near and with deep buffers.
pub(crate) const FIXED_SCHEDULES: usize = 6;

/// Which buffer candidates a realisation tries first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Prefer {
    /// The shortest detour (here to the buffer to the goal) first.
    Near,
    /// The farthest from the robot's home first (the detour a fifth as much): a buffer is in
    /// the way of a tunnel only when the tunnel's end lies beyond it, within a cone of
    /// directions that narrows with the buffer's distance from the home, so deep buffers are
    /// in the way of fewer events and the waits of a crowded scene chain less.
    Deep,
}

impl Prefer {
    fn index(self) -> usize {
        match self {
            Prefer::Near => 0,
            Prefer::Deep => 1,
        }
    }
}

/// How a realisation chooses buffers: which candidates first, and whether one of the few
/// first that fit is drawn at random (so that different schedules try different buffers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Choice {
    pub(crate) prefer: Prefer,
    pub(crate) spread: bool,
}

impl Choice {
    #[cfg(test)]
    /// The first candidate that fits, nearest first.
    pub(crate) const NEAR: Choice = Choice {
        prefer: Prefer::Near,
        spread: false,
    };
}

/// How far a schedule got: its actions, the arrangement they leave, which objects stand in a
/// buffer there, and which stand at their goal for good.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// The actions realised, in order.
    pub actions: Vec<Action>,
    /// The arrangement after them.
    pub positions: Vec<Point>,
    /// The objects' angles there (0 for discs; docs/MODEL.md, *Movable boxes*).
    pub angles: Vec<f64>,
    /// Objects waiting in a buffer.
    pub buffered: Vec<bool>,
    /// Objects at their goal whose goal is in the way of nothing still to happen.
    pub placed: Vec<bool>,
    /// What was realised: set by [`tight_plan`] for the schedule it returns.
    pub(crate) origin: Option<Origin>,
    /// The shifts of the realisation, as `(k, i, t2)`: object `i` shifted before the event at
    /// index `k` of the order (its buffer was in the way of that event), waiting for its
    /// arrival at index `t2`.
    pub(crate) shifts: Vec<(usize, usize, usize)>,
}

/// The schedule a [`Progress`] realises (opaque outside the crate): the twice-moving objects (a
/// bit set), the event order (indices into the events of that set's event graph) and the
/// buffer choice.
#[derive(Debug, Clone, PartialEq)]
pub struct Origin {
    pub(crate) twice: u64,
    pub(crate) order: Vec<usize>,
    pub(crate) choice: Choice,
}

impl Progress {
    /// Whether every object is placed.
    pub fn complete(&self) -> bool {
        self.placed.iter().all(|&p| p)
    }
}

/// Per object, its buffer candidates: drawn for one pose of the object, sorted by detour, each
/// with its own tunnel and direction bin (prepared as a scan reaches them).
pub(crate) struct GridCache {
    grids: Vec<Grid>,
    /// When set, no buffer is found past this instant, so that a realisation under way when
    /// the time limit ends stops at its next buffer instead of running on.
    deadline: Option<Instant>,
}

impl GridCache {
    /// No grid drawn yet for any of `n` objects.
    pub(crate) fn new(n: usize) -> Self {
        GridCache {
            grids: (0..n).map(|_| Grid::default()).collect(),
            deadline: None,
        }
    }

    /// [`GridCache::new`], finding no buffer past `deadline`.
    pub(crate) fn until(n: usize, deadline: Option<Instant>) -> Self {
        GridCache {
            deadline,
            ..GridCache::new(n)
        }
    }
}

/// Candidates prepared (tunnel, direction) before a scan needs more (then all the others are).
const FIRST_PREPARED: usize = 32;

/// One object's buffer candidates (see [`GridCache`]).
#[derive(Default)]
pub(crate) struct Grid {
    /// The pose they were drawn for.
    here: (Point, f64),
    /// Every candidate pose, in drawing order.
    poses: Vec<(Point, f64)>,
    /// The candidates ranked for each [`Prefer`] (by [`Prefer::index`]), sorted when first
    /// asked for.
    ranked: [Ranked; 2],
    /// Scratch of a draw.
    points: Vec<Point>,
    scratch: Vec<(u64, u32)>,
}

/// The candidates of a [`Grid`] in one order.
#[derive(Default)]
struct Ranked {
    /// Whether `keys` holds this draw's ranking.
    sorted: bool,
    /// `(key bits, index into poses)`, smallest key first, ties in drawing order.
    keys: Vec<(u64, u32)>,
    /// The candidates in order so far, with their tunnels and direction bins.
    entries: Vec<(Point, f64, Tunnel, Option<usize>)>,
}

impl Grid {
    /// Draws the candidates for object `i` standing at `here` (the same draws as always: the
    /// grid of [`jittered_grid`], each point with its [`candidate_angles`]).
    fn draw<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        i: usize,
        here: (Point, f64),
        buffers: &BufferParams,
        rng: &mut R,
    ) {
        self.points.clear();
        jittered_grid(scene, i, buffers, rng, &mut self.points);
        self.poses.clear();
        for &p in &self.points {
            self.poses
                .extend(candidate_angles(scene, i, p).into_iter().map(|a| (p, a)));
        }
        // Obstacles never move: candidates on one or with a tunnel through one go at once.
        if !scene.obstacles().is_empty() {
            self.poses.retain(|&(p, a)| {
                scene.obstacle_overlapping_at(i, p, a, BUFFER_TOL).is_none()
                    && scene.tunnel_clear_of_obstacles(&scene.tunnel_at(i, p, a), BUFFER_TOL)
            });
        }
        for r in &mut self.ranked {
            r.sorted = false;
        }
        self.here = here;
    }

    /// Ranks the candidates for `prefer` unless they are already (non-negative floats order
    /// like their bits; the drawing index breaks ties: the order of a stable sort on the key).
    fn rank(&mut self, scene: &Scene, i: usize, prefer: Prefer) {
        let Grid {
            here,
            poses,
            ranked,
            scratch,
            ..
        } = self;
        let r = &mut ranked[prefer.index()];
        if r.sorted {
            return;
        }
        let goal = scene.goals[i];
        let detour = |p: Point| (p - here.0).length() + (goal - p).length();
        let home = scene.home;
        let deepest = poses
            .iter()
            .map(|&(p, _)| (p - home).length())
            .fold(0.0, f64::max);
        r.keys.clear();
        r.keys.extend(poses.iter().enumerate().map(|(k, &(p, _))| {
            let key = match prefer {
                Prefer::Near => detour(p),
                Prefer::Deep => (deepest - (p - home).length()) + 0.2 * detour(p),
            };
            (key.to_bits(), k as u32)
        }));
        radix_sort(&mut r.keys, scratch);
        r.entries.clear();
        r.sorted = true;
    }

    /// The candidates in `prefer`'s order, as prepared so far.
    fn entries(&self, prefer: Prefer) -> &[(Point, f64, Tunnel, Option<usize>)] {
        &self.ranked[prefer.index()].entries
    }

    /// Prepares the next candidates in `prefer`'s order (at least one when any is left); false
    /// when all are.
    fn prepare_more(&mut self, scene: &Scene, i: usize, prefer: Prefer) -> bool {
        let Grid { poses, ranked, .. } = self;
        let r = &mut ranked[prefer.index()];
        let done = r.entries.len();
        if done == r.keys.len() {
            return false;
        }
        // The first few (most scans stop among them), then all the rest at once.
        let take = if done == 0 {
            FIRST_PREPARED.min(r.keys.len())
        } else {
            r.keys.len() - done
        };
        for &(_, k) in &r.keys[done..done + take] {
            let (p, a) = poses[k as usize];
            let bin = DirectionIndex::bin(scene.home, p);
            r.entries.push((p, a, scene.tunnel_at(i, p, a), bin));
        }
        true
    }
}

/// Sorts `keys` by their first member, ties in their current order (an LSD radix sort on
/// bytes, skipping the bytes all keys share): the order `sort_by_key` gives, without its
/// comparisons. `scratch` is working space.
pub(crate) fn radix_sort(keys: &mut Vec<(u64, u32)>, scratch: &mut Vec<(u64, u32)>) {
    let n = keys.len();
    if n < 2 {
        return;
    }
    scratch.clear();
    scratch.resize(n, (0, 0));
    let first = keys[0].0;
    let differ = keys.iter().fold(0u64, |acc, &(k, _)| acc | (k ^ first));
    for byte in 0..8 {
        let shift = 8 * byte;
        if (differ >> shift) & 0xff == 0 {
            continue;
        }
        let mut count = [0usize; 256];
        for &(k, _) in keys.iter() {
            count[((k >> shift) & 0xff) as usize] += 1;
        }
        let mut at = 0;
        for c in count.iter_mut() {
            let here = *c;
            *c = at;
            at += here;
        }
        for &e in keys.iter() {
            let d = ((e.0 >> shift) & 0xff) as usize;
            scratch[count[d]] = e;
            count[d] += 1;
        }
        std::mem::swap(keys, scratch);
    }
}

/// How long a buffer candidate can be kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fit {
    /// It cannot even be entered now.
    No,
    /// It is in the way of the event at this index of the order (or, at the arrival's index, its
    /// own tunnel is blocked when it is left): the object must shift before it.
    Until(usize),
    /// It serves until the arrival.
    Full,
}

/// Turns an event order into actions, choosing each buffer so that it is in the way of nothing
/// that happens while the object waits there. When no buffer serves the whole wait, the one that
/// serves longest is taken and the object shifts to another buffer just before the first event
/// it would be in the way of (one more step, where the search would need several). Stops at the
/// first event that cannot be realised and reports how far it got.
pub(crate) fn realise<R: Rng + ?Sized>(
    scene: &Scene,
    events: &[Event],
    order: &[usize],
    buffers: &BufferParams,
    rng: &mut R,
    grids: &mut GridCache,
    choice: Choice,
) -> Progress {
    let n = scene.len();
    let mut progress = Progress {
        actions: Vec::with_capacity(order.len()),
        positions: scene.starts.clone(),
        angles: (0..n).map(|i| start_angle(scene, i)).collect(),
        buffered: vec![false; n],
        placed: (0..n).map(|i| !off_goal(scene, i)).collect(),
        origin: None,
        shifts: Vec::new(),
    };
    // An object on its goal that must leave it is not placed until it comes back.
    for e in events {
        progress.placed[e.object] = false;
    }
    // Shifts due: (before this index of the order, object, index of its arrival).
    let mut shifts: Vec<(usize, usize, usize)> = Vec::new();
    let arrival = |t: usize, i: usize| {
        order[t + 1..]
            .iter()
            .position(|&y| events[y].object == i)
            .map(|d| t + 1 + d)
    };
    'events: for (t, &x) in order.iter().enumerate() {
        // Shifts due before this event, the latest scheduled first: a buffer chosen while
        // another object's shift was pending keeps out of that shift's way only if it is left
        // first.
        while let Some(k) = shifts.iter().rposition(|s| s.0 == t) {
            let (_, i, t2) = shifts.remove(k);
            let pos = &progress.positions;
            let ang = &progress.angles;
            let now = Timeline {
                scene,
                events,
                order,
                shifts: &shifts,
                pos,
                ang,
            };
            let wait = Wait {
                object: i,
                from: t,
                until: t2,
            };
            let Some(((b, ba), fit)) = pick_buffer(&now, wait, buffers, rng, grids, choice) else {
                break 'events;
            };
            let action = make_action(scene, i, (pos[i], ang[i]), (b, ba));
            // The planner's own check with its margins (a shift goes to a buffer).
            if !action_ok(scene, pos, ang, &progress.buffered, &action, true) {
                break 'events;
            }
            progress.positions[i] = b;
            progress.angles[i] = ba;
            progress.actions.push(action);
            if let Fit::Until(k) = fit {
                shifts.push((k, i, t2));
                progress.shifts.push((k, i, t2));
            }
        }
        let e = events[x];
        let i = e.object;
        let pos = &progress.positions;
        let ang = &progress.angles;
        let to = match e.kind {
            Kind::Move | Kind::Arrive => (scene.goals[i], goal_angle(scene, i)),
            Kind::Leave => {
                let Some(t2) = arrival(t, i) else {
                    break;
                };
                let now = Timeline {
                    scene,
                    events,
                    order,
                    shifts: &shifts,
                    pos,
                    ang,
                };
                let wait = Wait {
                    object: i,
                    from: t + 1,
                    until: t2,
                };
                match pick_buffer(&now, wait, buffers, rng, grids, choice) {
                    Some((b, fit)) => {
                        if let Fit::Until(k) = fit {
                            shifts.push((k, i, t2));
                            progress.shifts.push((k, i, t2));
                        }
                        b
                    }
                    None => break,
                }
            }
        };
        let action = make_action(scene, i, (pos[i], ang[i]), to);
        if !action_ok(
            scene,
            pos,
            ang,
            &progress.buffered,
            &action,
            e.kind == Kind::Leave,
        ) {
            break;
        }
        progress.positions[i] = to.0;
        progress.angles[i] = to.1;
        progress.buffered[i] = e.kind == Kind::Leave;
        progress.placed[i] = e.kind != Kind::Leave;
        progress.actions.push(action);
    }
    progress
}

/// The action moving object `i` from pose `from` to pose `to` (a disc's angles 0).
fn make_action(scene: &Scene, i: usize, from: (Point, f64), to: (Point, f64)) -> Action {
    if scene.is_box(i) {
        Action::posed(i, from.0, from.1, to.0, to.1)
    } else {
        Action::new(i, from.0, to.0)
    }
}

/// Where a realisation stands: the scene, the events and their order, the shifts still due
/// `(before this index of the order, object, index of its arrival)`, and the arrangement now.
struct Timeline<'a> {
    scene: &'a Scene,
    events: &'a [Event],
    order: &'a [usize],
    shifts: &'a [(usize, usize, usize)],
    pos: &'a [Point],
    ang: &'a [f64],
}

/// A wait in a buffer: `object` enters it now, before the event at index `from` of the order,
/// and leaves it at its arrival, the event at index `until`.
#[derive(Debug, Clone, Copy)]
struct Wait {
    object: usize,
    from: usize,
    until: usize,
}

/// The buffer for a wait: among the jittered grid, the first in `choice`'s order that serves
/// the whole wait, else the one that serves longest (at least past the event at `from`), or
/// `None` (also once the cache's deadline has passed).
fn pick_buffer<R: Rng + ?Sized>(
    now: &Timeline,
    wait: Wait,
    buffers: &BufferParams,
    rng: &mut R,
    grids: &mut GridCache,
    choice: Choice,
) -> Option<((Point, f64), Fit)> {
    let (scene, i, from) = (now.scene, wait.object, wait.from);
    let here = (now.pos[i], now.ang[i]);
    if grids.deadline.is_some_and(|d| Instant::now() >= d) {
        return None;
    }
    let grid = &mut grids.grids[i];
    if grid.poses.is_empty() || grid.here != here {
        // Drawn once per object and start for all sets and schedules (a shift draws afresh).
        grid.draw(scene, i, here, buffers, rng);
    }
    let prefer = choice.prefer;
    grid.rank(scene, i, prefer);
    let window = Window::new(now, wait);
    let mut longest: Option<((Point, f64), usize)> = None;
    // With `spread`, one of the few first buffers that fit is taken at random, so that
    // different schedules also try different buffers.
    let mut fitting: SmallVec<[(Point, f64); 4]> = SmallVec::new();
    let mut next = 0;
    loop {
        if next == grid.entries(prefer).len() && !grid.prepare_more(scene, i, prefer) {
            break;
        }
        let (b, ba, tb, bin) = grid.entries(prefer)[next];
        next += 1;
        let b = (b, ba);
        match window.fits(scene, b, &tb, bin) {
            Fit::Full if !choice.spread => return Some((b, Fit::Full)),
            Fit::Full => {
                fitting.push(b);
                if fitting.len() == fitting.inline_size() {
                    break;
                }
            }
            Fit::Until(k) if k > from && longest.is_none_or(|(_, l)| k > l) => {
                longest = Some((b, k));
            }
            _ => {}
        }
    }
    if !fitting.is_empty() {
        let pick = (rng.next_u64() % fitting.len() as u64) as usize;
        return Some((fitting[pick], Fit::Full));
    }
    longest.map(|(b, k)| (b, Fit::Until(k)))
}

/// What a buffer for object `i` must stay clear of while it waits (entered now, in arrangement
/// `pos`, before the event at index `from` of the order, and left at its arrival at index `t2`):
/// the objects standing now, and for every event in between the tunnels and goal it uses, with
/// the poses known at the arrival. Built once per choice of buffer, so that checking each
/// candidate constructs no tunnel but its own.
struct Window {
    object: usize,
    /// Objects other than the object itself, where they stand now.
    now: Vec<Body>,
    /// `now` by direction from the home: the bodies that may be in the way of a candidate.
    now_index: DirectionIndex,
    /// The events in between.
    steps: Vec<Step>,
    /// Objects known to stand somewhere at the arrival (objects waiting in buffers chosen later
    /// are unknown and skipped: their buffers are checked against this one when they are chosen).
    end: Vec<Body>,
    /// Index of the arrival.
    t2: usize,
}

/// One event (or shift) inside a [`Window`].
struct Step {
    /// Its index in the order.
    idx: usize,
    /// The picking tunnel of its object where that is known to stand.
    pick: Option<Tunnel>,
    /// For an event that takes a goal: the goal's tunnel and the object's shape there.
    goal: Option<(Tunnel, Body)>,
    /// Whether the event is another object's.
    other: bool,
    /// Whether it is another object's shift rather than an event of the order.
    shift: bool,
}

impl Window {
    fn new(now: &Timeline, wait: Wait) -> Window {
        let Timeline {
            scene,
            events,
            order,
            shifts,
            pos,
            ang,
        } = *now;
        let Wait {
            object: i,
            from,
            until: t2,
        } = wait;
        let mut known: Vec<Option<(Point, f64)>> =
            pos.iter().zip(ang).map(|(&p, &a)| Some((p, a))).collect();
        let others = |known: &[Option<(Point, f64)>]| -> Vec<Body> {
            known
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .filter_map(|(j, q)| q.map(|(q, a)| scene.body(j, q, a)))
                .collect()
        };
        let now = others(&known);
        let mut steps = Vec::new();
        for (idx, &y) in order.iter().enumerate().take(t2).skip(from) {
            let e = events[y];
            let j = e.object;
            let pick = known[j].map(|(p, a)| scene.tunnel_at(j, p, a));
            let goal = match e.kind {
                Kind::Move | Kind::Arrive => {
                    let (g, ga) = (scene.goals[j], goal_angle(scene, j));
                    known[j] = Some((g, ga));
                    Some((scene.tunnel_at(j, g, ga), scene.body(j, g, ga)))
                }
                Kind::Leave => {
                    known[j] = None;
                    None
                }
            };
            steps.push(Step {
                idx,
                pick,
                goal,
                other: j != i,
                shift: false,
            });
        }
        // Objects that shift from one buffer to another during the wait (just before the event
        // at their index) pick through their current buffer's tunnel then.
        for &(time, j, _) in shifts {
            if j != i && (from..t2).contains(&time) {
                steps.push(Step {
                    idx: time,
                    pick: Some(scene.tunnel_at(j, pos[j], ang[j])),
                    goal: None,
                    other: true,
                    shift: true,
                });
            }
        }
        // In time order, a shift before the event at its index (a stable sort keeps the events'
        // order).
        steps.sort_by_key(|s| (s.idx, !s.shift));
        // Every candidate's tunnel is at most this wide: a disc's is the path's, a box's at
        // most its circumradius either side.
        let hw = (0.5 * scene.path_width).max(scene.radii[i]);
        let now_index = DirectionIndex::new(scene.home, &now, scene.radii[i], hw, BUFFER_TOL);
        Window {
            object: i,
            now,
            now_index,
            steps,
            end: others(&known),
            t2,
        }
    }

    /// How long the object may wait at `b` (whose tunnel is `tb`): `b` must overlap nothing and
    /// block no tunnel of the events in between, and its own tunnel must be free when it is
    /// entered and when it is left.
    fn fits(&self, scene: &Scene, (b, ba): (Point, f64), tb: &Tunnel, bin: Option<usize>) -> Fit {
        let i = self.object;
        let body = scene.body(i, b, ba);
        let in_way = |q: &Body| q.blocks_tunnel(tb, BUFFER_TOL) || body.overlaps(q, BUFFER_TOL);
        // Only the bodies the index names can be in the way (the same answer as all of them).
        let blocked_now = || match bin.map(|k| self.now_index.near_bin(k)) {
            Some((always, here)) => always
                .iter()
                .chain(here)
                .any(|&j| in_way(&self.now[j as usize])),
            None => self.now.iter().any(in_way),
        };
        if !scene.inside_at(i, b, ba, BUFFER_TOL)
            || !scene.tunnel_clear_of_walls(tb, BUFFER_TOL)
            || blocked_now()
        {
            return Fit::No;
        }
        for step in &self.steps {
            if step
                .pick
                .is_some_and(|t| body.blocks_tunnel(&t, BUFFER_TOL))
            {
                return Fit::Until(step.idx);
            }
            // `b` must not be in the way of the event, and the goal taken must not close `b`'s
            // own tunnel (the object could then neither shift nor arrive).
            if let Some((tg, g)) = &step.goal
                && (body.blocks_tunnel(tg, BUFFER_TOL)
                    || body.overlaps(g, BUFFER_TOL)
                    || (step.other && g.blocks_tunnel(tb, BUFFER_TOL)))
            {
                return Fit::Until(step.idx);
            }
        }
        if self.end.iter().all(|q| !q.blocks_tunnel(tb, BUFFER_TOL)) {
            Fit::Full
        } else {
            Fit::Until(self.t2)
        }
    }
}

/// The subsets of `0..n` with `size` members, as bit sets in increasing order (`n <= 16`).
fn sets_of_size(n: usize, size: usize) -> impl Iterator<Item = u64> {
    (0u64..1 << n).filter(move |t| t.count_ones() as usize == size)
}

/// The fewest steps of any plan in which every object moves at most twice, if buffers can
/// always be found: objects off their goal plus the smallest set `F` whose event graph is
/// acyclic (at least the tight bound's feedback vertex set). A bound for such plans only (an
/// object moving three times could in principle save moves elsewhere); `None` for scenes of
/// more than 16 objects.
pub fn two_move_bound(scene: &Scene) -> Option<usize> {
    let n = scene.len();
    if n > 16 {
        return None;
    }
    let conflicts = Conflicts::new(scene);
    let n_off = conflicts.off.iter().filter(|&&o| o).count();
    let min_size = min_feedback_vertex_set(&precedence_graph(scene)).len();
    (min_size..=n).find_map(|size| {
        sets_of_size(n, size)
            .any(|twice| {
                event_graph(&conflicts, twice).is_some_and(|(events, graph)| {
                    schedule(scene, &events, &graph, Style::LeaveLate, &mut || 0).is_some()
                })
            })
            .then_some(n_off + size)
    })
}

/// Search nodes of the event bound's search ([`Conflicts::cheapest_set`]) whose cheapest set, when it
/// finds one, a first plan beyond [`ENUMERATE_SETS_UP_TO`] objects realises after its greedy
/// sets. First plans, density 8, six scenes each (steps in all): 24 objects 229 -> 224, 32
/// objects 333 -> 328, 40 objects 445 -> 421 (one scene 82 -> 64: its greedy set was far from
/// the cheapest); at 60 objects the search rarely finishes within it (with 20,000 nodes: 710 ->
/// 702, but first plans twice as slow; as the first plan of `--anytime` only, 20 scenes of 60
/// objects at density 8, 10 s: 1.256 -> 1.261 of the tight bound, one scene past the limit).
/// Tried before the greedy sets instead: 40 objects 426. Stops at the deadline too.
const CHEAPEST_SET_NODES: u64 = 5_000;

/// Scenes with more objects than this are too large to enumerate the sets of twice-moving
/// objects by size; [`tight_plan`] builds sets greedily for them instead.
pub const ENUMERATE_SETS_UP_TO: usize = 16;

/// Greedy sets tried for a scene of more than [`ENUMERATE_SETS_UP_TO`] objects.
const GREEDY_SETS: usize = 4;

/// From this many objects on, a greedy set drops the members it does not need ([`prune`]).
const PRUNE_FROM: usize = 32;

/// A set of twice-moving objects whose event graph is acyclic, built greedily: a feedback vertex
/// set of the precedence graph (from a bounded search), then, while there is no schedule, the
/// object that never moves but is in the way of an event, or a once-moving object on a cycle of
/// the event graph (every cycle has one: waits only start cycles, and a cycle of arrivals alone
/// would be a cycle of the goal dependency graph). Among the objects of a cycle the one with the
/// most event-graph edges is taken; `pick` (any draw) breaks ties, so that different draws give
/// different sets. `None` when objects run out (a scene no two-move plan solves).
pub(crate) fn greedy_set(
    c: &Conflicts,
    seed: &[usize],
    varied: bool,
    pick: &mut dyn FnMut() -> u64,
) -> Option<u64> {
    let n = c.off.len();
    let mut twice: u64 = seed.iter().fold(0, |m, &i| m | 1 << i);
    for _ in 0..=n {
        let (events, graph) = match events_or_static(c, twice) {
            Ok(g) => g,
            Err(i) if twice >> i & 1 == 0 => {
                twice |= 1 << i;
                continue;
            }
            Err(_) => return None,
        };
        let Some(cycle) = find_cycle(&graph) else {
            return Some(twice);
        };
        let mut degree = vec![0usize; events.len()];
        for (x, targets) in graph.iter().enumerate() {
            degree[x] += targets.len();
            for &y in targets {
                degree[y] += 1;
            }
        }
        let noise = pick();
        // Varied: one edge more or less is a tie.
        let spread = if varied { noise >> 63 } else { 0 };
        let chosen = cycle
            .iter()
            .copied()
            .filter(|&x| events[x].kind == Kind::Move)
            .max_by_key(|&x| {
                let h = (x as u64 ^ noise).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                (degree[x] as u64 + (h >> 32) % (spread + 1), h)
            })?;
        twice |= 1 << events[chosen].object;
    }
    None
}

/// `twice` without the members it does not need: each member, in index order, leaves the set
/// when the event graph stays acyclic without it (and no object that then never moves is in the
/// way of an event). Growing a set cycle by cycle can make earlier members redundant.
pub(crate) fn prune(c: &Conflicts, mut twice: u64) -> u64 {
    let mut members = twice;
    while members != 0 {
        let i = members.trailing_zeros() as usize;
        members &= members - 1;
        let without = twice & !(1u64 << i);
        if events_or_static(c, without).is_ok_and(|(_, graph)| find_cycle(&graph).is_none()) {
            twice = without;
        }
    }
    twice
}

/// The smallest plan this model finds. Up to [`ENUMERATE_SETS_UP_TO`] objects it tries sets `F`
/// of objects that move twice in order of size (from the minimum feedback vertex set of the
/// precedence graph up), realising at most `max_sets` of them; beyond, a few sets built greedily
/// (a feedback vertex set of the precedence graph, grown by the object in the way or a
/// once-moving object on each remaining cycle of the event graph). Stops at `deadline` or once
/// `cancel` reads `true` (both checked after every schedule). Returns the complete plan with the fewest steps (then the
/// least relocation), or else the schedule that placed the most objects (a good start for the
/// search), or `None` when no set has a schedule.
pub fn tight_plan<R: Rng + ?Sized>(
    scene: &Scene,
    buffers: &BufferParams,
    max_sets: usize,
    deadline: Option<Instant>,
    cancel: Option<&AtomicBool>,
    rng: &mut R,
) -> Option<Progress> {
    tight_plan_varied(scene, buffers, max_sets, deadline, cancel, false, rng)
}

/// [`tight_plan`], with `varied` sets beyond [`ENUMERATE_SETS_UP_TO`] objects: each greedy set
/// starts from the feedback vertex set less one member drawn from `rng`, and the object taken
/// from a cycle of the event graph is drawn among those of the most and the second most edges,
/// so that restarts (`--anytime`) try other sets than the first plan's. With `varied` false it
/// is [`tight_plan`].
pub fn tight_plan_varied<R: Rng + ?Sized>(
    scene: &Scene,
    buffers: &BufferParams,
    max_sets: usize,
    deadline: Option<Instant>,
    cancel: Option<&AtomicBool>,
    varied: bool,
    rng: &mut R,
) -> Option<Progress> {
    let n = scene.len();
    let conflicts = Conflicts::new(scene);
    let mut best: Option<Progress> = None;
    let mut grids = GridCache::until(n, deadline);
    let n_off = conflicts.off.iter().filter(|&&o| o).count();
    let past_deadline = || {
        deadline.is_some_and(|d| Instant::now() >= d)
            || cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    };
    if n > ENUMERATE_SETS_UP_TO {
        let fvs = feedback_vertex_bounds(&precedence_graph(scene), TIGHT_BOUND_SEARCH_NODES).set;
        let mut seen = Vec::new();
        // The cheapest set with an acyclic event graph, when the event bound's search finds it
        // within a small budget (first plans only: restarts draw other sets).
        let cheapest = if varied {
            None
        } else {
            conflicts
                .cheapest_set(fvs.len(), CHEAPEST_SET_NODES, &past_deadline)
                .set
        };
        for round in 0..GREEDY_SETS + usize::from(cheapest.is_some()) {
            if past_deadline() {
                break;
            }
            let mut seed_set = fvs.clone();
            if varied && !seed_set.is_empty() {
                seed_set.remove((rng.next_u64() % seed_set.len() as u64) as usize);
            }
            // After the greedy sets (tried first: see `CHEAPEST_SET_NODES`).
            let grown = if round == GREEDY_SETS {
                cheapest
            } else {
                greedy_set(&conflicts, &seed_set, varied, &mut || rng.next_u64())
            };
            let Some(grown) = grown else {
                break;
            };
            // Pruned from PRUNE_FROM objects on, and for varied sets: fewer twice-moving
            // objects, but harder to realise (first plans, density 8, four scenes each: pruned
            // 43, 40, 43, 36 steps against grown 42, 39, 41, 38 at 24 objects; 78, 91, 78, 73
            // against 79, 91, 84, 79 at 40; 148 against 155 on one 60-object scene).
            let twice = if varied || n >= PRUNE_FROM {
                prune(&conflicts, grown)
            } else {
                grown
            };
            if seen.contains(&twice) {
                continue;
            }
            seen.push(twice);
            let Some((events, graph)) = event_graph(&conflicts, twice) else {
                continue;
            };
            let mut more = || !past_deadline();
            let orders = Orders {
                scene,
                twice,
                events: &events,
                graph: &graph,
                buffers,
            };
            if !orders.realise(SCHEDULES, rng, &mut grids, &mut best, &mut more) {
                break;
            }
        }
        return best;
    }
    let mut tried = 0;
    let min_size = min_feedback_vertex_set(&precedence_graph(scene)).len();
    let mut first_acyclic: Option<usize> = None;
    for size in min_size..=n {
        // Sets of this size give at least `n_off + size` steps: stop when a complete plan is
        // that short already. Among complete plans, fewer steps (shifts count) and then less
        // relocation win.
        if best
            .as_ref()
            .is_some_and(|b| b.complete() && b.actions.len() <= n_off + size)
        {
            return best;
        }
        for twice in sets_of_size(n, size) {
            if past_deadline() {
                return best;
            }
            let Some((events, graph)) = event_graph(&conflicts, twice) else {
                continue;
            };
            // Several schedules per set: which buffers fit depends on the order of the events.
            // At the smallest size that has an acyclic event graph (the two-move bound), until a
            // plan meets that bound, many more are tried.
            let at_bound = *first_acyclic.get_or_insert(size) == size;
            let optimal = best
                .as_ref()
                .is_some_and(|b| b.complete() && b.actions.len() == n_off + size);
            let schedules = if at_bound && !optimal {
                SCHEDULES_AT_BOUND
            } else {
                SCHEDULES
            };
            let mut more = || {
                tried += 1;
                tried < max_sets && !past_deadline()
            };
            let orders = Orders {
                scene,
                twice,
                events: &events,
                graph: &graph,
                buffers,
            };
            if !orders.realise(schedules, rng, &mut grids, &mut best, &mut more) {
                return best;
            }
        }
    }
    best
}

/// One set's event graph, to be realised in several orders.
struct Orders<'a> {
    scene: &'a Scene,
    twice: u64,
    events: &'a [Event],
    graph: &'a [Vec<usize>],
    buffers: &'a BufferParams,
}

impl Orders<'_> {
    /// Realises up to `schedules` event orders (the fixed styles first, then random orders),
    /// keeping in `best` the complete plan with the fewest steps (then the least relocation), or
    /// else the schedule that placed the most objects. Asks `more` after each realisation and
    /// returns false when it said to stop.
    fn realise<R: Rng + ?Sized>(
        &self,
        schedules: usize,
        rng: &mut R,
        grids: &mut GridCache,
        best: &mut Option<Progress>,
        more: &mut dyn FnMut() -> bool,
    ) -> bool {
        let placed = |p: &Progress| p.placed.iter().filter(|&&x| x).count();
        let relocation = |p: &Progress| p.actions.iter().map(Action::distance).sum::<f64>();
        for k in 0..schedules {
            let (style, prefer) = style(k);
            let Some(order) = schedule(self.scene, self.events, self.graph, style, &mut || {
                rng.next_u64()
            }) else {
                break;
            };
            let choice = Choice {
                prefer,
                spread: style == Style::Random,
            };
            let mut progress = realise(
                self.scene,
                self.events,
                &order,
                self.buffers,
                rng,
                grids,
                choice,
            );
            let better = match &*best {
                None => true,
                Some(b) if b.complete() => {
                    progress.complete()
                        && (progress.actions.len(), relocation(&progress))
                            < (b.actions.len(), relocation(b))
                }
                Some(b) => progress.complete() || placed(&progress) > placed(b),
            };
            if better {
                progress.origin = Some(Origin {
                    twice: self.twice,
                    order,
                    choice,
                });
                *best = Some(progress);
            }
            if !more() {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::lower_bounds;
    use crate::test_scenes::{SWAP, paper_floor};
    use crate::validate::{check_action, validate};
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 128, ..Default::default() })]

        /// The radix sort gives the order of a stable sort on the key: random keys with many
        /// repeats and shared bytes, and detour bits of real floats.
        #[test]
        fn the_radix_sort_is_a_stable_sort_by_key(
            raw in proptest::collection::vec((0u64..40, proptest::bool::ANY, 0.0f64..1e3), 0..600),
        ) {
            let keys: Vec<(u64, u32)> = raw
                .iter()
                .enumerate()
                .map(|(k, &(small, float, x))| {
                    let key = if float { x.to_bits() } else { small << 40 | small };
                    (key, k as u32)
                })
                .collect();
            let mut expected = keys.clone();
            expected.sort_by_key(|&(k, _)| k);
            let mut got = keys;
            radix_sort(&mut got, &mut Vec::new());
            proptest::prop_assert_eq!(got, expected);
        }
    }

    /// Past its deadline the constructive planner finds no buffer, so a realisation under way
    /// stops instead of running on: the swap's order (object 0 through a buffer) is realised
    /// completely with no deadline and stops at the buffer with one that has passed.
    #[test]
    fn no_buffer_is_found_past_the_deadline() {
        let s = paper_floor(SWAP);
        let conflicts = Conflicts::new(&s);
        let (events, graph) = event_graph(&conflicts, 1).expect("object 0 twice is acyclic");
        let order = schedule(&s, &events, &graph, Style::LeaveLate, &mut || 0).unwrap();
        let params = BufferParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let full = realise(
            &s,
            &events,
            &order,
            &params,
            &mut rng,
            &mut GridCache::new(2),
            Choice::NEAR,
        );
        assert!(full.complete());
        let past = Instant::now().checked_sub(std::time::Duration::from_secs(1));
        let mut late = GridCache::until(2, past);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let cut = realise(
            &s,
            &events,
            &order,
            &params,
            &mut rng,
            &mut late,
            Choice::NEAR,
        );
        assert!(!cut.complete());
        assert!(cut.actions.len() < full.actions.len());
    }

    #[test]
    fn swap_meets_the_tight_bound() {
        // The two-disc swap (docs/MODEL.md, *File formats*): each object's placing tunnel sweeps
        // through the other's start, so one object must wait in a buffer: 3 steps, the tight bound.
        let s = paper_floor(SWAP);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = tight_plan(&s, &BufferParams::default(), 64, None, None, &mut rng).unwrap();
        assert!(p.complete());
        let m = validate(&s, &p.actions).unwrap();
        assert_eq!(m.steps, 3);
        assert_eq!(m.lower_bound_steps_tight, Some(3));
        assert_eq!(two_move_bound(&s), Some(3));
    }

    #[test]
    fn two_move_bound_is_at_least_the_tight_bound() {
        for n in 4..=7 {
            for i in 0..6 {
                let s = crate::generate::paper_instance(n, 5, i);
                let b = two_move_bound(&s).unwrap();
                let lb = lower_bounds(&s);
                assert!(b >= lb.steps_tight, "n={n} i={i}: {b} < {}", lb.steps_tight);
                assert!(
                    b <= 2 * lb.steps,
                    "n={n} i={i}: every object moving twice suffices"
                );
            }
        }
    }

    #[test]
    fn monotone_scene_moves_each_object_once() {
        // A column straight in front of the robot, to be moved sideways: the front one first.
        let s = paper_floor(
            r#"{"id": "far", "start": [10.0, 15.0], "goal": [17.0, 15.0]},
               {"id": "near", "start": [10.0, 5.0], "goal": [3.0, 5.0]}"#,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let p = tight_plan(&s, &BufferParams::default(), 64, None, None, &mut rng).unwrap();
        assert!(p.complete());
        let m = validate(&s, &p.actions).unwrap();
        assert_eq!(m.steps, 2);
        assert_eq!(s.ids[p.actions[0].object], "near");
        assert_eq!(lower_bounds(&s).steps_tight, 2);
    }

    #[test]
    fn scenes_too_large_to_enumerate_get_greedy_schedules() {
        // 20 objects: past ENUMERATE_SETS_UP_TO, the sets come from `greedy_set`. On these
        // three instances every schedule completes (measured), and each plan is valid.
        for i in 0..3 {
            let s = crate::generate::instance(&crate::generate::SuiteParams::scaled(20), 20, 0, i);
            assert!(s.len() > ENUMERATE_SETS_UP_TO);
            let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
            let p = tight_plan(&s, &BufferParams::default(), 4096, None, None, &mut rng).unwrap();
            assert!(p.complete(), "instance {i}: placed {:?}", p.placed);
            let m = validate(&s, &p.actions).unwrap();
            let lb = lower_bounds(&s);
            assert!(m.steps >= lb.steps_tight);
            assert!(m.steps <= 2 * lb.steps, "instance {i}: {} steps", m.steps);
        }
    }

    /// The schedule a plan reports is the one that realises it: its order is a topological
    /// order of its set's event graph, and realising it again with the same draws gives the
    /// same actions.
    #[test]
    fn a_plan_reports_the_schedule_it_realises() {
        let s = crate::generate::instance(&crate::generate::SuiteParams::scaled(20), 20, 0, 1);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = tight_plan(&s, &BufferParams::default(), 4096, None, None, &mut rng).unwrap();
        let o = p.origin.clone().expect("the schedule");
        let (events, graph) = event_graph(&Conflicts::new(&s), o.twice).expect("acyclic");
        assert_eq!(o.order.len(), events.len());
        let mut at = vec![usize::MAX; events.len()];
        for (k, &x) in o.order.iter().enumerate() {
            at[x] = k;
        }
        for (x, targets) in graph.iter().enumerate() {
            for &y in targets {
                assert!(at[x] < at[y], "event {x} must come before {y}");
            }
        }
        // Without the random spread, the same grids give the same buffers.
        let choice = Choice {
            spread: false,
            ..o.choice
        };
        let again = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut grids = GridCache::new(s.len());
            let params = BufferParams::default();
            realise(&s, &events, &o.order, &params, &mut rng, &mut grids, choice).actions
        };
        let a = again(5);
        assert!(!a.is_empty());
        assert_eq!(a, again(5));
        // Other draws may stop short of the end (no buffer found), never with an invalid step.
        if let Err(v) = validate(&s, &a) {
            assert_eq!(
                (v.rule, v.step),
                (crate::validate::Rule::Goal, a.len()),
                "{v:?}"
            );
        }
    }

    #[test]
    fn a_realisation_records_every_shift() {
        // Density 8, 24 objects: crowded enough that buffers are in the way and objects shift.
        let s = crate::generate::instance(
            &crate::generate::SuiteParams::scaled_density(24, 8.0),
            24,
            0,
            0,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = tight_plan(&s, &BufferParams::default(), 4096, None, None, &mut rng).unwrap();
        assert!(p.complete());
        let o = p.origin.clone().expect("the schedule");
        let (events, _) = event_graph(&Conflicts::new(&s), o.twice).expect("acyclic");
        // One action per event and one per shift.
        assert!(
            !p.shifts.is_empty(),
            "the scene should make some object shift"
        );
        assert_eq!(p.actions.len(), o.order.len() + p.shifts.len());
        let mut moves = vec![0usize; s.len()];
        for a in &p.actions {
            moves[a.object] += 1;
        }
        for &(k, i, t2) in &p.shifts {
            // A shift comes before the event it makes way for, by the time of the arrival.
            assert!(k <= t2, "shift ({k}, {i}, {t2})");
            let arrival = events[o.order[t2]];
            assert_eq!(arrival.object, i);
            assert_eq!(arrival.kind, Kind::Arrive);
        }
        // Every object moves once per event of its own and once per shift.
        for (i, &moved) in moves.iter().enumerate() {
            let shifts = p.shifts.iter().filter(|&&(_, j, _)| j == i).count();
            let events_of_i = o.order.iter().filter(|&&x| events[x].object == i).count();
            assert_eq!(moved, events_of_i + shifts, "object {i}");
        }
    }

    #[test]
    fn complete_plans_are_valid_on_the_suite() {
        for n in 4..=8 {
            for i in 0..8 {
                let s = crate::generate::paper_instance(n, 3, i);
                let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
                let p =
                    tight_plan(&s, &BufferParams::default(), 256, None, None, &mut rng).unwrap();
                if p.complete() {
                    let m = validate(&s, &p.actions).unwrap();
                    assert!(m.steps >= lower_bounds(&s).steps_tight);
                } else {
                    // A partial schedule is a valid prefix: replaying it must succeed.
                    let mut pos = s.starts.clone();
                    let mut ang = s.start_angles.clone();
                    for (t, a) in p.actions.iter().enumerate() {
                        check_action(&s, &pos, &ang, t, a).unwrap();
                        pos[a.object] = a.to;
                        ang[a.object] = a.to_angle;
                    }
                    assert_eq!(pos, p.positions);
                    assert_eq!(ang, p.angles);
                }
            }
        }
    }
}
