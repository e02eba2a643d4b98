//! The bodies of softplan's fuzz targets, one public function per reader.
//!
//! Each function takes arbitrary bytes, parses them with the reader a `softplan` command uses,
//! and, when the text parses, runs what the command would do next, cheaply: build the model and
//! evaluate its algorithms at `q = 0`, resolve a task against the default robot, check an
//! imported trajectory and prepare its simulation, prepare and run a short simulation with the
//! settings. Any panic (index out of bounds, `unreachable!`, a failed debug assertion, integer
//! overflow: the fuzz build has debug assertions on) is a finding; typed errors are the expected
//! outcome of bad input and are ignored.
//!
//! The libFuzzer entry points in `fuzz_targets/` call these functions, and so does the stable
//! test `tests/tests/fuzz_corpus.rs`, which replays every committed corpus file
//! (`fuzz/corpus/<target>/*`) without nightly.
//!
//! Harness limits (documented, deliberate): inputs whose sizes would make one execution slow or
//! allocate without bound (a soft joint with more than [`MAX_DISKS`] disks, a circle task with
//! more than [`MAX_CIRCLE_POINTS`] way points, simulations of more than [`MAX_SIM_TICKS`] ticks)
//! are parsed and validated but not built or run. Size limits on the readers themselves are the
//! readers' own concern.

use std::sync::{Arc, OnceLock};

use softplan_model::{RobotDescription, RobotModel, Segment, SoftArm, algorithms, load_robot_str};
use softplan_planner::{CheckSettings, RateLimit, TaskFile, TaskSpec, TrajectoryFormat};
use softplan_sim::{Reference, ReferenceTrajectory, Simulation, SimulationSettings};

/// Name the fuzzed text has in error messages.
const SOURCE: &str = "<fuzz>";

/// Largest `disks` of a soft joint whose model the harness builds.
pub const MAX_DISKS: u32 = 64;
/// Largest circle `count` the harness expands into way points.
pub const MAX_CIRCLE_POINTS: usize = 10_000;
/// Largest number of plant ticks (times integrator sub-steps) the harness prepares or runs.
pub const MAX_SIM_TICKS: f64 = 4_000.0;
/// Longest imported trajectory \[s\] whose simulation the harness prepares.
pub const MAX_TRAJECTORY_S: f64 = 2.0;

/// The shipped default robot (`robots/bellows_arm.toml`), built once.
fn default_robot() -> &'static Arc<dyn RobotModel> {
    static ARM: OnceLock<Arc<dyn RobotModel>> = OnceLock::new();
    ARM.get_or_init(|| Arc::new(SoftArm::default_robot()))
}

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// Evaluate every algorithm of `model` once at `q = 0`, `qd = 0`, `qdd = 0` (and at the middle of
/// the joint limits), as `softplan model` and the planner's first step would.
fn exercise_model(model: &dyn RobotModel) {
    let nq = model.nq();
    let mut data = model.create_data();
    let zero = vec![0.0; nq];
    let limits = model.limits();
    let mid: Vec<f64> = (0..nq)
        .map(|i| {
            let m = 0.5 * (limits.lower[i] + limits.upper[i]);
            if m.is_finite() { m } else { 0.0 }
        })
        .collect();
    for q in [&zero, &mid] {
        let _ = algorithms::forward_kinematics(model, &mut data, q);
        let _ = algorithms::tip_jacobian(model, &mut data, q);
        let _ = algorithms::rnea(model, &mut data, q, &zero, &zero);
        let _ = algorithms::gravity(model, &mut data, q);
        let _ = algorithms::bias(model, &mut data, q, &zero);
        let _ = algorithms::mass_matrix(model, &mut data, q);
        let _ = algorithms::forward_dynamics(model, &mut data, q, &zero, &zero);
        let _ = algorithms::inverse_dynamics(model, &mut data, q, &zero, &zero);
        if model.actuation().is_some() {
            let _ = algorithms::pressures(model, &mut data, q, &zero, &zero);
            let _ = algorithms::static_pressures(model, &mut data, q);
        }
    }
    let _ = softplan_planner::reach(model);
}

fn description_too_big(d: &RobotDescription) -> bool {
    d.segments
        .iter()
        .any(|s| matches!(s, Segment::SoftJoint(j) if j.disks > MAX_DISKS))
}

/// Robot description TOML (`--robot arm.toml`): parse, serialize and re-parse, build the soft
/// arm, evaluate its algorithms.
pub fn robot_toml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(d) = RobotDescription::from_toml_str(text, SOURCE) else {
        return;
    };
    // What parsed serializes, and the serialized text parses again.
    let again = d
        .to_toml_string()
        .and_then(|s| RobotDescription::from_toml_str(&s, SOURCE));
    if let Err(e) = again {
        panic!("a parsed robot description does not round-trip: {e}");
    }
    if description_too_big(&d) {
        return;
    }
    // Built as `--robot arm.toml` builds it: through the model's format registry.
    let Ok(arm) = load_robot_str(text, "toml", SOURCE, None) else {
        return;
    };
    exercise_model(arm.as_ref());
}

/// URDF (`--robot arm.urdf`): parse with the default tip link and build the chain through the
/// model's format registry, evaluate its algorithms.
pub fn urdf(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(chain) = load_robot_str(text, "urdf", SOURCE, None) else {
        return;
    };
    exercise_model(chain.as_ref());
}

/// Task TOML (`softplan plan --task`): parse, serialize and re-parse, resolve the start, the task
/// and the settings against the default robot.
pub fn task_toml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(task) = TaskFile::from_toml_str(text, SOURCE) else {
        return;
    };
    let again = task
        .to_toml()
        .and_then(|s| TaskFile::from_toml_str(&s, SOURCE));
    if let Err(e) = again {
        panic!("a parsed task file does not round-trip: {e}");
    }
    if let TaskSpec::Circle { count, .. } = task.task
        && count > MAX_CIRCLE_POINTS
    {
        return;
    }
    let _ = task.resolve(default_robot().as_ref());
}

fn trajectory(data: &[u8], format: TrajectoryFormat) {
    let Some(text) = text(data) else { return };
    let model = default_robot();
    let Ok(imported) = softplan_planner::parse_trajectory(text, SOURCE, format, model.as_ref())
    else {
        return;
    };
    let traj = &imported.trajectory;
    // `softplan check`: the rate bound of the plan's summary, else the lag bound.
    let rate_limit = traj
        .summary
        .as_ref()
        .map(|s| s.rate_limit)
        .unwrap_or(RateLimit::Lag);
    for rate_limit in [rate_limit, RateLimit::ConstantBox { rate_pa_s: None }] {
        let cs = CheckSettings {
            rate_limit,
            ..CheckSettings::default()
        };
        let _ = traj.check(model.as_ref(), &cs);
    }
    // `softplan simulate --trajectory`: the reference, prepared (not run).
    let reference = ReferenceTrajectory {
        t: traj.t.clone(),
        q: traj.q.clone(),
        qd: traj.qd.clone(),
        qdd: Some(traj.qdd.clone()),
        pressures: Some(traj.pressures.clone()),
        p_dot: Some(traj.p_dot.clone()),
        tip: Some(traj.tip.clone()),
    };
    let Ok(act) = model.pressure_actuation() else {
        return;
    };
    if reference.validate(model.nq(), act.num_chambers()).is_err() {
        return;
    }
    let duration = traj.duration();
    if !(duration.is_finite() && duration <= MAX_TRAJECTORY_S) {
        return;
    }
    let settings = SimulationSettings {
        settle_time_s: 0.1,
        ..SimulationSettings::default()
    };
    let _ = Simulation::new(
        Arc::clone(model),
        &Reference::Trajectory(reference),
        &settings,
    );
}

/// Trajectory JSON (`softplan check` / `simulate --trajectory x.json`, plain or plan format):
/// import for the default robot, check, prepare the simulation.
pub fn trajectory_json(data: &[u8]) {
    trajectory(data, TrajectoryFormat::Json);
}

/// Trajectory CSV (`softplan check` / `simulate --trajectory x.csv`): import for the default
/// robot, check, prepare the simulation.
pub fn trajectory_csv(data: &[u8]) {
    trajectory(data, TrajectoryFormat::Csv);
}

/// Simulation settings JSON (`softplan simulate --settings`): parse, validate for the default
/// robot, prepare and (when short) run a step response.
pub fn sim_settings_json(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(settings) = SimulationSettings::from_json_str(text, SOURCE) else {
        return;
    };
    let model = default_robot();
    let nq = model.nq();
    if settings.validate(nq).is_err() {
        return;
    }
    let c = &settings.controller;
    let ticks = settings.settle_time_s
        * c.pressure_rate_hz
        * f64::from(settings.integrator.substeps.max(1));
    if !(ticks.is_finite() && ticks <= MAX_SIM_TICKS) {
        return;
    }
    let mut to = vec![0.0; nq];
    to[0] = 0.2;
    let reference = Reference::Step {
        from: vec![0.0; nq],
        to,
    };
    let Ok(sim) = Simulation::new(Arc::clone(model), &reference, &settings) else {
        return;
    };
    let _ = sim.run();
}
