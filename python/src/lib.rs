//! The Python package `msmcts`: a thin layer over the `rearrangement` library (docs/MODEL.md,
//! *Python*). Instances and plans go in as dicts in the JSON formats of docs/MODEL.md, *File
//! formats*, or as paths to such files, and come out as dicts; every rule, message and plan is
//! the library's, so a plan made here is the plan `msmcts plan` writes.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rearrangement::generate::{
    BOX_TRIES, OBSTACLE_TRIES, SCALED_DENSITY, SuiteParams, suite_instance_name, try_instance,
    try_instance_with_boxes, try_instance_with_obstacles,
};
use rearrangement::plan::PlanFile;
use rearrangement::planner::PlanOptions;
use rearrangement::registry::{
    DEFAULT_PLANNER, PLANNER_NAMES, check_threads, planner_with_threads,
};
use rearrangement::render::{scene_svg, storyboard_svg};
use rearrangement::run::{Outcome, plan_checked};
use rearrangement::scene::{Instance, MAX_MAGNITUDE, Scene, SceneError};
use rearrangement::validate::{Violation, lower_bounds as scene_lower_bounds, validate_plan_file};
use serde_json::Value;

create_exception!(
    msmcts,
    InvalidPlan,
    PyValueError,
    "A plan that breaks a rule of the model (docs/MODEL.md, *Actions and plans*).\n\n\
     Attributes: ``step`` (index of the offending action; the number of actions for the goal \
     rule), ``rule`` (``\"from\"``, ``\"to\"``, ``\"pick-tunnel\"``, ``\"place-tunnel\"``, \
     ``\"goal\"``, ``\"unknown-object\"``, or one of the execution rules of docs/MODEL.md, \
     *Execution*: ``\"reach-out-of-range\"``, ``\"rotation-blocked\"``, \
     ``\"waypoints-mismatch\"``; for a box turned inside the shelf without keeping its angle to \
     the arm, ``\"grasp-angle\"``) and ``message`` (the validator's sentence, also \
     ``str(error)``). A subclass of ``ValueError``."
);

/// How often the waiting thread takes the GIL to look for a pending signal (Ctrl-C).
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// How long an interrupted call waits for the planner to see its cancel flag before raising.
const STOP_WAIT: Duration = Duration::from_millis(50);

/// Largest accepted `time_limit` (the command line's bound).
const MAX_TIME_LIMIT_S: f64 = 1e6;

/// Largest object count `generate` accepts (the command line's bound).
const MAX_OBJECTS: u64 = 1000;

/// Largest obstacle count `generate` accepts (the command line's bound).
const MAX_OBSTACLES: u64 = 100;

/// Deepest nesting of lists and dicts read from Python (as deep as JSON text may nest).
const MAX_DEPTH: usize = 128;

// ---------------------------------------------------------------------------------------------
// Python values in: dicts (read as JSON values) or paths.

/// `path.key`, or `key` at the root: the field paths of the library's messages.
fn field_key(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A `ValueError` naming a field of a dict argument: `field: problem` (or `arg: problem` at the
/// root of the argument).
fn field_error(arg: &str, field: &str, problem: impl std::fmt::Display) -> PyErr {
    let where_ = if field.is_empty() { arg } else { field };
    PyValueError::new_err(format!("{where_}: {problem}"))
}

/// Reads a Python object as a JSON value: dicts with str keys, lists and tuples, str, int,
/// float, bool and None. A float that is not finite, or anything else, is an error naming its
/// field.
fn json_value(arg: &str, obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(field_error(
            arg,
            path,
            format!("nested more than {MAX_DEPTH} levels deep"),
        ));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Value::from(v));
        }
        if let Ok(v) = obj.extract::<u64>() {
            return Ok(Value::from(v));
        }
        // Beyond 64 bits: as a float (every such number is out of the model's range anyway).
        let v: f64 = obj
            .extract()
            .map_err(|_| field_error(arg, path, "is out of range (an integer beyond 1e308)"))?;
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| field_error(arg, path, "must be a finite number"));
    }
    if obj.is_instance_of::<PyFloat>() {
        let v: f64 = obj.extract()?;
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| field_error(arg, path, "must be a finite number"));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(field_error(
                    arg,
                    path,
                    format!("keys must be strings, got {}", type_name(&k)),
                ));
            };
            let key = key.to_cow()?.into_owned();
            let value = json_value(arg, &v, &field_key(path, &key), depth + 1)?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(json_value(arg, &item?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(Value::Array(items));
    }
    Err(field_error(
        arg,
        path,
        format!("cannot be read as JSON (a {})", type_name(obj)),
    ))
}

/// The name of an object's type, for messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

/// Where an instance or a plan comes from.
enum Source {
    /// A dict, read as a JSON value.
    Value(Value),
    /// A path (`str` or `os.PathLike`) to a JSON file.
    File(PathBuf),
}

/// Reads an argument that is a dict or a path. A `str` is always a path.
fn source(arg: &str, obj: &Bound<'_, PyAny>) -> PyResult<Source> {
    if obj.is_instance_of::<PyDict>() {
        return Ok(Source::Value(json_value(arg, obj, "", 0)?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let text = s.to_cow()?;
        if text.trim_start().starts_with('{') {
            return Err(PyValueError::new_err(format!(
                "{arg}: a str is a path, and this one looks like JSON text: pass json.loads(text) \
                 instead"
            )));
        }
        return Ok(Source::File(PathBuf::from(text.into_owned())));
    }
    if obj.hasattr("__fspath__")? {
        return Ok(Source::File(obj.extract::<PathBuf>()?));
    }
    Err(PyTypeError::new_err(format!(
        "{arg}: expected a dict or a path (str or os.PathLike), got {}",
        type_name(obj)
    )))
}

/// `path: field: problem`, the command line's message for a bad file (less its `error: `).
fn file_error(path: &Path, e: &SceneError) -> PyErr {
    if e.field.is_empty() {
        PyValueError::new_err(format!("{}: {}", path.display(), e.problem))
    } else {
        PyValueError::new_err(format!("{}: {}: {}", path.display(), e.field, e.problem))
    }
}

/// `field: problem` for a dict argument (`arg: problem` where the whole dict is at fault).
fn value_error(arg: &str, e: &SceneError) -> PyErr {
    field_error(arg, &e.field, &e.problem)
}

/// Reads a whole file, with the command line's message when it cannot.
fn read_text(path: &Path) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|e| {
        PyValueError::new_err(format!("{}: cannot read the file: {e}", path.display()))
    })
}

/// The checked scene of an instance argument, with its wall checks set by `check_walls` (`None`:
/// the instance's `"check_walls"`).
fn load_scene_walls(obj: &Bound<'_, PyAny>, check_walls: Option<bool>) -> PyResult<Scene> {
    let mut scene = load_scene(obj)?;
    if let Some(walls) = check_walls {
        scene.check_walls = walls;
    }
    Ok(scene)
}

/// The checked scene of an instance argument.
fn load_scene(obj: &Bound<'_, PyAny>) -> PyResult<Scene> {
    match source("instance", obj)? {
        Source::Value(v) => {
            let inst = Instance::from_value(v).map_err(|e| value_error("instance", &e))?;
            Scene::from_instance(&inst).map_err(|e| value_error("instance", &e))
        }
        Source::File(path) => {
            let text = read_text(&path)?;
            Scene::from_json(&text).map_err(|e| file_error(&path, &e))
        }
    }
}

/// The plan file of a plan argument, its actions' angles checked against the objects' shapes
/// of `scene` (a box's action needs `from_angle` and `to_angle`, a disc's carries neither);
/// object ids are resolved later, by the validator.
fn load_plan(obj: &Bound<'_, PyAny>, scene: &Scene) -> PyResult<PlanFile> {
    let (plan, path) = match source("plan", obj)? {
        Source::Value(v) => (
            PlanFile::from_value(v).map_err(|e| value_error("plan", &e))?,
            None,
        ),
        Source::File(path) => {
            let text = read_text(&path)?;
            let plan = PlanFile::from_json(&text).map_err(|e| file_error(&path, &e))?;
            (plan, Some(path))
        }
    };
    plan.check_angles(scene).map_err(|e| match &path {
        Some(path) => file_error(path, &e),
        None => value_error("plan", &e),
    })?;
    Ok(plan)
}

/// A non-negative integer argument (bools are refused: `seed=True` is a mistake).
fn uint(arg: &str, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        return Err(PyTypeError::new_err(format!(
            "{arg}: expected an int, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<u64>().map_err(|_| {
        PyValueError::new_err(format!(
            "{arg}: must be an integer from 0 to {}, got {obj}",
            u64::MAX
        ))
    })
}

// ---------------------------------------------------------------------------------------------
// Values out.

/// A JSON text as Python values (`json.loads`): the plan dict is the plan file `msmcts plan`
/// writes, read back.
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A serialisable value as Python values.
fn to_python<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyValueError::new_err(format!("cannot serialise the result: {e}")))?;
    from_json(py, &text)
}

/// `msmcts.InvalidPlan` for a violation, with its `step`, `rule` and `message`.
fn invalid_plan(py: Python<'_>, v: &Violation) -> PyErr {
    let err = InvalidPlan::new_err(v.message.clone());
    let value = err.value(py);
    let attributes = [
        value.setattr("step", v.step),
        value.setattr("rule", v.rule.as_str()),
        value.setattr("message", v.message.as_str()),
    ];
    match attributes.into_iter().find_map(Result::err) {
        Some(e) => e,
        None => err,
    }
}

// ---------------------------------------------------------------------------------------------
// The API.

/// Plans an instance and returns the plan as a dict (docs/MODEL.md, *File formats*).
///
/// ``instance`` is a dict in the instance format or a path (``str`` or ``os.PathLike``) to such
/// a file; a ``str`` is always a path (JSON text goes through ``json.loads`` first).
///
/// The plan is checked by the validator before it is returned: ``{"solved": True, "actions":
/// [...], "metrics": {...}, "planner": ...}``, the same JSON ``msmcts plan`` writes. Each action
/// carries its execution (docs/MODEL.md, *Execution*): ``retrieval_reach`` (the reach at which
/// the robot turns) and ``waypoints`` (six ``[x, y]`` points: home, from, the turn's two ends,
/// to, home); the metrics include ``executed_gripper_distance`` and
/// ``full_retrieval_gripper_distance``. When no plan is found (the budget ran out, or none
/// exists) the result is ``{"solved": False, "actions": [], "reason": "...", ...}``: never an
/// exception. An instance whose static obstacles make it unsolvable is answered at once, with a
/// reason naming the object and what blocks it.
///
/// Arguments: ``planner`` (a name from ``planners()``), ``seed`` (the planner's random choices),
/// ``time_limit`` (wall-clock seconds, at most 1e6; ``None`` only together with ``iterations``),
/// ``iterations`` (a search budget: with the same seed the plan is the same on every machine),
/// ``anytime`` (keep improving until the budget ends, then return the best plan), ``threads``
/// (1 to 64: every MS-MCTS stage is searched by that many trees on as many threads, the
/// iterations split evenly over them; the same seed and the same ``threads`` give the same
/// plan, a different ``threads`` in general another one; more than 1 only for the MS-MCTS
/// family, the planners of ``planners()`` named ``ms-mcts...``; anything else raises
/// ``ValueError``), ``check_walls`` (``None``: the instance's ``"check_walls"``; ``True`` or
/// ``False`` overrides it: with walls checked, tunnels and turns may not cross the side or back
/// walls, and a start or goal tunnel that crosses one makes the instance unsolvable, answered at
/// once).
///
/// The GIL is released while the planner runs, so other Python threads go on. Ctrl-C (or any
/// signal whose handler raises) stops the planner through its cancel flag and raises
/// ``KeyboardInterrupt`` within about 0.1 s.
///
/// Raises ``ValueError`` for bad input (the message names the file or field and the problem;
/// a planner that cannot plan the scene at all, a baseline given boxes, names itself) and
/// ``TypeError`` for an argument of the wrong type.
#[pyfunction]
#[pyo3(
    signature = (instance, planner = DEFAULT_PLANNER, seed = None, time_limit = Some(60.0), iterations = None, anytime = false, threads = None, check_walls = None),
    text_signature = "(instance, planner='ms-mcts-fvs', seed=0, time_limit=60.0, iterations=None, anytime=False, threads=1, check_walls=None)"
)]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    instance: &Bound<'py, PyAny>,
    planner: &str,
    seed: Option<&Bound<'py, PyAny>>,
    time_limit: Option<f64>,
    iterations: Option<&Bound<'py, PyAny>>,
    anytime: bool,
    threads: Option<&Bound<'py, PyAny>>,
    check_walls: Option<bool>,
) -> PyResult<Bound<'py, PyAny>> {
    let seed = seed.map(|s| uint("seed", s)).transpose()?.unwrap_or(0);
    let iterations = iterations.map(|i| uint("iterations", i)).transpose()?;
    let threads = threads
        .map(|t| uint("threads", t))
        .transpose()?
        .unwrap_or(1);
    let threads = usize::try_from(threads).unwrap_or(usize::MAX);
    let time_limit = match time_limit {
        None if iterations.is_none() => {
            return Err(PyValueError::new_err(
                "time_limit: None is allowed only with iterations (a search without a time \
                 limit needs an iteration budget)",
            ));
        }
        None => None,
        Some(s) if s.is_finite() && s > 0.0 && s <= MAX_TIME_LIMIT_S => {
            Some(Duration::from_secs_f64(s))
        }
        Some(s) => {
            return Err(PyValueError::new_err(format!(
                "time_limit: must be a positive number of seconds up to {MAX_TIME_LIMIT_S}, got \
                 {s}"
            )));
        }
    };
    let Some(chosen) = planner_with_threads(planner, threads) else {
        return Err(PyValueError::new_err(format!(
            "planner: unknown planner {planner:?} (known: {})",
            PLANNER_NAMES.join(", ")
        )));
    };
    check_threads(planner, threads).map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    let scene = load_scene_walls(instance, check_walls)?;
    let name = chosen.name().to_string();
    // A planner that refuses the scene outright (a baseline given boxes) is bad input for it,
    // as on the command line (exit 2 there).
    if let Some(reason) = chosen.refuses(&scene) {
        return Err(PyValueError::new_err(format!("planner: {name}: {reason}")));
    }
    let cancel = Arc::new(AtomicBool::new(false));
    let options = PlanOptions {
        time_limit,
        iterations,
        anytime,
        cancel: Some(Arc::clone(&cancel)),
    };
    let (tx, rx) = mpsc::channel();
    let worker_scene = scene.clone();
    std::thread::Builder::new()
        .name("msmcts plan".to_string())
        .spawn(move || {
            let outcome = plan_checked(chosen, &worker_scene, &options, seed);
            // The caller may have been interrupted and gone; nothing to do then.
            let _ = tx.send(outcome);
        })
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "cannot start the planner thread: {e}"
            ))
        })?;
    let outcome = wait_for_plan(py, rx, &cancel, &name)?;
    from_json(py, &outcome.plan_file(&scene, &name).to_json())
}

/// Waits for the planner without the GIL, taking it every [`SIGNAL_POLL`] to run Python's signal
/// handlers. When one raises (Ctrl-C: `KeyboardInterrupt`), the planner is told to stop through
/// its cancel flag and the exception goes to the caller.
fn wait_for_plan(
    py: Python<'_>,
    mut rx: Receiver<Outcome>,
    cancel: &AtomicBool,
    name: &str,
) -> PyResult<Outcome> {
    loop {
        // The receiver is not `Sync`, so it moves into the detached closure and back out.
        let (received, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match received {
            Ok(outcome) => return Ok(outcome),
            Err(RecvTimeoutError::Disconnected) => {
                return Ok(Outcome::Failed {
                    reason: format!("planner {name} crashed"),
                });
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    // A moment for the planner to see the flag, so it does not run on.
                    py.detach(move || {
                        let _ = rx.recv_timeout(STOP_WAIT);
                    });
                    return Err(interrupt);
                }
            }
        }
    }
}

/// Checks a plan against the rules of the model and returns its metrics as a dict.
///
/// ``instance`` and ``plan`` are dicts in the formats of docs/MODEL.md, *File formats*, or paths
/// to such files (a plan may carry extra keys). The metrics are those ``msmcts validate``
/// prints: ``steps``, ``relocation_distance``, ``gripper_distance``,
/// ``full_retrieval_gripper_distance``, ``executed_gripper_distance`` (only when every action
/// gives its ``retrieval_reach``), ``lower_bound_steps``, ``lower_bound_relocation``,
/// ``lower_bound_steps_tight`` (and ``lower_bound_steps_tight_exact: False`` when that bound is
/// not the exact one), ``optimality_gap`` (``steps - lower_bound_steps_tight``: 0 proves the
/// plan optimal in steps; docs/MODEL.md, *Metrics and lower bounds*). The tolerance gives no
/// shortcut (docs/MODEL.md, *Tunnels and tolerances*): each action is judged where its object
/// stands, a ``to`` within ``1e-4`` of the object's goal at the goal, and a start within
/// ``1e-4`` of its goal is the goal.
///
/// Raises ``InvalidPlan`` (a ``ValueError``, with ``step``, ``rule`` and ``message``) for a plan
/// that breaks a rule, an unknown object id, a static obstacle in the way and the three
/// execution rules (a reach out of range, a turn that sweeps through an object or a wall,
/// waypoints that are not those of the reach) included; ``ValueError`` for bad input.
///
/// ``check_walls``: ``None`` judges walls as the instance says, a bool overrides it.
#[pyfunction]
#[pyo3(signature = (instance, plan, check_walls = None))]
fn validate<'py>(
    py: Python<'py>,
    instance: &Bound<'py, PyAny>,
    plan: &Bound<'py, PyAny>,
    check_walls: Option<bool>,
) -> PyResult<Bound<'py, PyAny>> {
    let scene = load_scene_walls(instance, check_walls)?;
    let plan = load_plan(plan, &scene)?;
    match py.detach(|| validate_plan_file(&scene, &plan)) {
        Ok(mut metrics) => {
            // The judge reports no planning time: it did not plan.
            metrics.planning_time_s = None;
            to_python(py, &metrics)
        }
        Err(v) => Err(invalid_plan(py, &v)),
    }
}

/// The lower bounds on any valid plan of an instance (docs/MODEL.md, *Metrics and lower
/// bounds*), as a dict: ``steps`` (objects off their goal), ``relocation`` (sum of start-goal
/// distances), ``steps_tight`` (``steps`` plus the cheapest set of objects that must move twice
/// or more: a minimum feedback vertex set of the precedence graph, raised by the event bound)
/// and ``steps_tight_exact`` (whether that search finished; when not, ``steps_tight`` is a
/// weaker bound that still holds). ``check_walls`` is accepted as in ``plan`` (the bounds
/// hold with and without wall checks).
#[pyfunction]
#[pyo3(signature = (instance, check_walls = None))]
fn lower_bounds<'py>(
    py: Python<'py>,
    instance: &Bound<'py, PyAny>,
    check_walls: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = load_scene_walls(instance, check_walls)?;
    let lb = py.detach(|| scene_lower_bounds(&scene));
    let d = PyDict::new(py);
    d.set_item("steps", lb.steps)?;
    d.set_item("relocation", lb.relocation)?;
    d.set_item("steps_tight", lb.steps_tight)?;
    d.set_item("steps_tight_exact", lb.steps_tight_exact)?;
    Ok(d)
}

/// Instances of the paper's benchmark suite (docs/MODEL.md, *The benchmark suite*) as a list of
/// instance dicts: instances ``0 .. count-1`` for ``objects`` objects and ``seed``, the ones
/// ``msmcts generate --objects N --seed S --count C`` writes.
///
/// With ``obstacles=K`` (0 to 100), each instance also gets ``K`` static obstacles ``obs0``,
/// ``obs1``, ... (docs/MODEL.md, *Static obstacles*): the objects are those of the instance
/// without obstacles, and the instances are the ones ``msmcts generate ... --obstacles K``
/// writes. When an instance has no room for all ``K`` (1,000 rejected draws for one), it keeps
/// the obstacles it has and a ``UserWarning`` says so (the command line's note on stderr).
///
/// With ``scaled=True``, the instances of the scaled suite instead (docs/MODEL.md, *The
/// benchmark suite*): a square floor of side ``max(20, sqrt(400 objects / density))``, ``density``
/// (objects per 20 x 20 floor, any positive number; 8 is the paper's hard level) 6 unless given;
/// the ones ``msmcts generate --objects N --scaled [--density K]`` writes. ``density`` without
/// ``scaled=True`` is a ``ValueError``.
///
/// With ``boxes=B`` (0 to ``objects``), ``B`` objects of each instance become movable boxes
/// (docs/MODEL.md, *Movable boxes*): the same centres as without, half extents and start and
/// goal angles drawn from a stream of their own; the instances ``msmcts generate ... --boxes B``
/// writes (obstacles, when asked for, are drawn after the boxes). An object with no valid box
/// draw in 1,000 tries stays a disc, and a ``UserWarning`` names it.
#[pyfunction]
#[pyo3(
    signature = (objects, seed, count = None, obstacles = None, scaled = false, density = None, boxes = None),
    text_signature = "(objects, seed, count=1, obstacles=0, scaled=False, density=None, boxes=0)"
)]
#[allow(clippy::too_many_arguments)]
fn generate<'py>(
    py: Python<'py>,
    objects: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    count: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    scaled: bool,
    density: Option<f64>,
    boxes: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let n = uint("objects", objects)?;
    let seed = uint("seed", seed)?;
    let count = count.map(|c| uint("count", c)).transpose()?.unwrap_or(1);
    let k = obstacles
        .map(|o| uint("obstacles", o))
        .transpose()?
        .unwrap_or(0);
    if k > MAX_OBSTACLES {
        return Err(PyValueError::new_err(format!(
            "obstacles: must be at most {MAX_OBSTACLES}, got {k}"
        )));
    }
    let k = k as usize;
    if n == 0 || n > MAX_OBJECTS {
        return Err(PyValueError::new_err(format!(
            "objects: must be between 1 and {MAX_OBJECTS}, got {n}"
        )));
    }
    let n = n as usize;
    let params = match (scaled, density) {
        (false, None) => SuiteParams::paper(),
        (false, Some(_)) => {
            return Err(PyValueError::new_err(
                "density: only with scaled=True (the paper's suite has a fixed 20 x 20 floor)",
            ));
        }
        (true, density) => {
            let k = density.unwrap_or(SCALED_DENSITY);
            if !(k.is_finite() && k > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "density: must be a positive number of objects per 20 x 20 floor, got {k}"
                )));
            }
            let params = SuiteParams::scaled_density(n, k);
            if !params.width.is_finite() || params.width > MAX_MAGNITUDE {
                return Err(PyValueError::new_err(format!(
                    "density: {k} gives {n} objects a floor of side {}, above {MAX_MAGNITUDE}",
                    params.width
                )));
            }
            params
        }
    };
    let b = boxes.map(|o| uint("boxes", o)).transpose()?.unwrap_or(0);
    if b > n as u64 {
        return Err(PyValueError::new_err(format!(
            "boxes: must be at most the number of objects, got {b} boxes for {n} objects"
        )));
    }
    let b = b as usize;
    let out = PyList::empty(py);
    for i in 0..count {
        // A long list can be stopped with Ctrl-C between instances.
        py.check_signals()?;
        let index = usize::try_from(i)
            .map_err(|_| PyValueError::new_err(format!("count: {count} is too large")))?;
        let (scene, kept_discs) = py
            .detach(|| {
                if b > 0 {
                    let obstacles = (k > 0).then_some(k);
                    try_instance_with_boxes(&params, n, seed, index, b, obstacles)
                        .map(|made| (made.scene, made.kept_discs))
                } else if k == 0 {
                    try_instance(&params, n, seed, index).map(|s| (s, Vec::new()))
                } else {
                    try_instance_with_obstacles(&params, n, seed, index, k).map(|s| (s, Vec::new()))
                }
            })
            .map_err(|e| PyValueError::new_err(format!("objects: {e}")))?;
        let stem = suite_instance_name(
            n,
            seed,
            scaled.then(|| density.unwrap_or(SCALED_DENSITY)),
            (k > 0).then_some(k),
            (b > 0).then_some(b),
            index,
        );
        if !kept_discs.is_empty() {
            let ids: Vec<&str> = kept_discs.iter().map(|&j| scene.ids[j].as_str()).collect();
            let note = format!(
                "{stem}: {} of {b} boxes ({} stayed discs: no valid draw in {BOX_TRIES} tries)",
                b - kept_discs.len(),
                ids.join(", "),
            );
            let warning = py.get_type::<PyUserWarning>();
            PyErr::warn(py, &warning, &std::ffi::CString::new(note)?, 1)?;
        }
        if scene.obstacles().len() < k {
            let note = format!(
                "{stem}: {} of {k} obstacles (no room for more in {OBSTACLE_TRIES} draws)",
                scene.obstacles().len(),
            );
            let warning = py.get_type::<PyUserWarning>();
            PyErr::warn(py, &warning, &std::ffi::CString::new(note)?, 1)?;
        }
        out.append(from_json(py, &scene.to_instance().to_json())?)?;
    }
    Ok(out)
}

/// A picture of an instance as SVG text; with ``plan``, the plan step by step (the plan is
/// validated first: an invalid plan raises ``InvalidPlan`` and is not drawn). The pictures of
/// ``msmcts render``.
#[pyfunction]
#[pyo3(signature = (instance, plan = None))]
fn render_svg(
    py: Python<'_>,
    instance: &Bound<'_, PyAny>,
    plan: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let scene = load_scene(instance)?;
    let Some(plan) = plan.filter(|p| !p.is_none()) else {
        return Ok(py.detach(|| scene_svg(&scene)));
    };
    let plan = load_plan(plan, &scene)?;
    let actions = py.detach(|| {
        validate_plan_file(&scene, &plan)?;
        // Validated: every id is known.
        plan.actions(&scene).map_err(|u| Violation {
            step: u.step,
            rule: rearrangement::validate::Rule::UnknownObject,
            objects: Vec::new(),
            message: u.to_string(),
        })
    });
    match actions {
        Ok(actions) => Ok(py.detach(|| storyboard_svg(&scene, &actions))),
        Err(v) => Err(invalid_plan(py, &v)),
    }
}

/// The planner names ``plan`` accepts, in the order the benchmark reports them; the default is
/// ``DEFAULT_PLANNER``.
#[pyfunction]
fn planners() -> Vec<&'static str> {
    PLANNER_NAMES.to_vec()
}

/// Multi-Stage MCTS rearrangement planning for discs and boxes in a shelf open at the front.
///
/// ``plan``, ``validate``, ``lower_bounds``, ``generate``, ``render_svg`` and ``planners``, with
/// instances and plans as dicts in the JSON formats of the command line (or paths to such
/// files). See docs/MODEL.md, *Python*.
///
/// This is the compiled core, ``msmcts._core``; import ``msmcts``, which re-exports it.
#[pymodule(name = "_core")]
mod msmcts_module {
    #[pymodule_export]
    use super::{InvalidPlan, generate, lower_bounds, plan, planners, render_svg, validate};

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("DEFAULT_PLANNER", rearrangement::registry::DEFAULT_PLANNER)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add(
            "__all__",
            [
                "__version__",
                "InvalidPlan",
                "DEFAULT_PLANNER",
                "generate",
                "lower_bounds",
                "plan",
                "planners",
                "render_svg",
                "validate",
            ],
        )?;
        Ok(())
    }
}
