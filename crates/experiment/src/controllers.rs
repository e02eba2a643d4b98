//! The registry of outer controllers by name, like `softplan_optim::create` for optimizers: the
//! one place that builds the controller of a simulation. Adding a controller is one entry of
//! [`REGISTRY`]: a name, a line of description, the simulator's controller settings its runs use,
//! and how to build it for a prepared [`Simulation`] from what it aims at.
//!
//! | name | what |
//! |---|---|
//! | `pid` (also `default`) | the joint PID with the lag-compensated feedforward of the planned pressures |
//! | `paper-pid` | the paper's PID-only cascade (same gains, no feedforward) |
//! | `feedforward-uncompensated` | the joint PID with the planned pressures fed forward without lag compensation |
//! | `mpc` | the closed-loop replanner of `softplan-mpc` (docs/closed-loop.md) |
//!
//! The settings of the controllers that have their own ([`ControllerOptions`]) are validated once,
//! when a [`Controller`] is chosen ([`Controller::new`]), before anything is planned or simulated.

use softplan_mpc::{MpcController, MpcSettings, Target, TrackReference};
use softplan_planner::Trajectory;
use softplan_sim::{
    ControllerSettings, OuterController, Reference, Simulation, SimulationResult,
    SimulationSettings,
};

use crate::error::{ExperimentError, Stage};

/// What a controller aims at, beyond the simulation's reference.
#[derive(Clone, Copy, Debug)]
pub enum Aim<'a> {
    /// Only the simulation's reference (a step or a trajectory): what the joint PID tracks.
    Reference,
    /// An offline plan, with its timing (the replanner tracks its tip and joints).
    Track(&'a Trajectory),
    /// Way points in turn, the last the goal, from the measured state with no plan (the paper's
    /// Algorithm 1 run online) \[m\].
    Goal(&'a [[f64; 3]]),
}

/// The settings of the controllers that have their own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerOptions {
    /// The closed-loop replanner's settings (`mpc`).
    pub mpc: MpcSettings,
}

/// A controller of the registry, as [`controllers`] lists it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ControllerInfo {
    /// Its name.
    pub name: &'static str,
    /// Other names it answers to.
    pub aliases: &'static [&'static str],
    /// One line on what it is.
    pub summary: &'static str,
    /// Whether it needs a plan or goal points ([`Aim::Track`] or [`Aim::Goal`]) besides the
    /// simulation's reference.
    pub needs_target: bool,
}

/// Builds the outer controller of one run from the prepared simulation.
type Build = for<'s> fn(
    &'s Simulation,
    &Aim<'_>,
    &ControllerOptions,
) -> Result<Box<dyn OuterController + 's>, ExperimentError>;

/// One entry of the registry.
struct Entry {
    info: ControllerInfo,
    /// The simulator's controller settings (loop rates, joint and pressure PID, feedforward) of
    /// runs with this controller.
    settings: fn() -> ControllerSettings,
    /// Check the options this controller uses.
    validate: fn(&ControllerOptions) -> Result<(), ExperimentError>,
    build: Build,
}

fn no_options(_: &ControllerOptions) -> Result<(), ExperimentError> {
    Ok(())
}

/// The simulator's own joint PID of the run's settings (gains resolved, integrators preset for a
/// bumpless start).
fn joint_pid<'s>(
    sim: &'s Simulation,
    _: &Aim<'_>,
    _: &ControllerOptions,
) -> Result<Box<dyn OuterController + 's>, ExperimentError> {
    let act = sim
        .model()
        .pressure_actuation()
        .stage(|| "building the joint PID")?;
    Ok(Box::new(sim.default_controller(act)))
}

fn uncompensated() -> ControllerSettings {
    ControllerSettings::preset("feedforward-uncompensated")
        .unwrap_or_else(|_| unreachable!("a preset of the simulator"))
}

fn validate_mpc(o: &ControllerOptions) -> Result<(), ExperimentError> {
    Ok(o.mpc.validate()?)
}

/// The replanner, its pressure loop's lag as the run's settings and plant make it.
fn mpc<'s>(
    sim: &'s Simulation,
    aim: &Aim<'_>,
    options: &ControllerOptions,
) -> Result<Box<dyn OuterController + 's>, ExperimentError> {
    let model = sim.model().as_ref();
    let target = match aim {
        Aim::Track(traj) => Target::Track(TrackReference::new(model, traj)?),
        Aim::Goal(points) => Target::Goal {
            points: points.to_vec(),
        },
        Aim::Reference => {
            return Err(ExperimentError::ControllerNeeds {
                controller: "mpc".into(),
                needs: "tracks a planned trajectory or steers to goal points: give it one".into(),
            });
        }
    };
    let c = &sim.settings().controller;
    let lag = c.feedforward.effective_lag_scale(
        sim.plant().pressure_dynamics().command_kind(),
        c.pressure.kp,
    );
    Ok(Box::new(MpcController::new(
        model,
        &options.mpc,
        target,
        lag,
    )?))
}

/// Every controller, in the order [`controllers`] lists them.
static REGISTRY: [Entry; 4] = [
    Entry {
        info: ControllerInfo {
            name: "pid",
            aliases: &["default"],
            summary: "joint PID plus the lag-compensated feedforward of the planned pressures",
            needs_target: false,
        },
        settings: ControllerSettings::default,
        validate: no_options,
        build: joint_pid,
    },
    Entry {
        info: ControllerInfo {
            name: "paper-pid",
            aliases: &[],
            summary: "the paper's PID-only cascade: joint PID and pressure PID, no feedforward",
            needs_target: false,
        },
        settings: ControllerSettings::paper_pid,
        validate: no_options,
        build: joint_pid,
    },
    Entry {
        info: ControllerInfo {
            name: "feedforward-uncompensated",
            aliases: &[],
            summary: "joint PID plus the planned pressures fed forward without lag compensation",
            needs_target: false,
        },
        settings: uncompensated,
        validate: no_options,
        build: joint_pid,
    },
    Entry {
        info: ControllerInfo {
            name: "mpc",
            aliases: &[],
            summary: "the closed-loop replanner: a horizon of Eq. 2 solved at every joint tick from the measured state",
            needs_target: true,
        },
        settings: ControllerSettings::default,
        validate: validate_mpc,
        build: mpc,
    },
];

/// Every controller of the registry.
pub fn controllers() -> impl Iterator<Item = &'static ControllerInfo> {
    REGISTRY.iter().map(|e| &e.info)
}

fn find(name: &str) -> Result<&'static Entry, ExperimentError> {
    REGISTRY
        .iter()
        .find(|e| e.info.name == name || e.info.aliases.contains(&name))
        .ok_or_else(|| ExperimentError::UnknownController {
            name: name.to_string(),
            known: REGISTRY
                .iter()
                .flat_map(|e| std::iter::once(e.info.name).chain(e.info.aliases.iter().copied()))
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// A controller chosen by name, its options checked.
#[derive(Clone, Debug)]
pub struct Controller {
    entry: &'static Entry,
    name: String,
    options: ControllerOptions,
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry")
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

impl Controller {
    /// The controller called `name` (a name or an alias) with `options`; the options it uses are
    /// validated here, once.
    pub fn new(name: &str, options: ControllerOptions) -> Result<Self, ExperimentError> {
        let entry = find(name)?;
        (entry.validate)(&options)?;
        Ok(Controller {
            entry,
            name: name.to_string(),
            options,
        })
    }

    /// The name it was chosen by (an alias stays an alias: it labels the runs).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its registry entry.
    pub fn info(&self) -> &'static ControllerInfo {
        &self.entry.info
    }

    /// Its options.
    pub fn options(&self) -> &ControllerOptions {
        &self.options
    }

    /// The simulator's controller settings (rates, joint and pressure PID, feedforward) of runs
    /// with this controller.
    pub fn settings(&self) -> ControllerSettings {
        (self.entry.settings)()
    }

    /// The outer controller of a run of `sim`.
    pub fn build<'s>(
        &self,
        sim: &'s Simulation,
        aim: &Aim<'_>,
    ) -> Result<Box<dyn OuterController + 's>, ExperimentError> {
        (self.entry.build)(sim, aim, &self.options)
    }

    /// Prepare and run one simulation of `reference` with `settings` under this controller
    /// (`settings.controller` as given: see [`Self::settings`] for this controller's own).
    pub fn simulate(
        &self,
        model: &std::sync::Arc<dyn softplan_model::RobotModel>,
        reference: &Reference,
        settings: &SimulationSettings,
        aim: &Aim<'_>,
    ) -> Result<SimulationResult, ExperimentError> {
        let sim = Simulation::new(std::sync::Arc::clone(model), reference, settings)?;
        let mut outer = self.build(&sim, aim)?;
        Ok(sim.run_with(outer.as_mut())?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases_resolve_and_unknown_names_list_the_known() {
        let names: Vec<&str> = controllers().map(|c| c.name).collect();
        assert_eq!(
            names,
            ["pid", "paper-pid", "feedforward-uncompensated", "mpc"]
        );
        let d = Controller::new("default", ControllerOptions::default()).unwrap();
        assert_eq!((d.name(), d.info().name), ("default", "pid"));
        assert_eq!(d.settings(), ControllerSettings::default());
        let p = Controller::new("paper-pid", ControllerOptions::default()).unwrap();
        assert_eq!(p.settings(), ControllerSettings::paper_pid());
        assert!(!p.settings().feedforward.enabled);
        let u = Controller::new("feedforward-uncompensated", ControllerOptions::default()).unwrap();
        assert!(u.settings().feedforward.enabled && !u.settings().feedforward.lag_compensation);
        match Controller::new("nope", ControllerOptions::default()) {
            Err(ExperimentError::UnknownController { name, known }) => {
                assert_eq!(name, "nope");
                assert_eq!(
                    known,
                    "pid, default, paper-pid, feedforward-uncompensated, mpc"
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_replanner_settings_are_checked_when_it_is_chosen() {
        let mut options = ControllerOptions::default();
        options.mpc.knots = 0;
        let e = Controller::new("mpc", options.clone()).unwrap_err();
        assert!(e.to_string().contains("mpc.knots"), "{e}");
        // Controllers that do not use them do not check them.
        Controller::new("pid", options).unwrap();
    }
}
