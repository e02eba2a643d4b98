//! `softplan simulate`: execute a planned trajectory (or a step of joint angles) through the
//! joint-PID -> pressure-PID -> valve cascade on a nominal or hardware-like plant, and write the
//! time series and the paper-style tracking statistics.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use serde::Serialize;
use softplan_experiment::Aim;
use softplan_sim::{
    IntegratorSettings, PlantSettings, Reference, RunSummary, Simulation, SimulationSettings,
    TrackingStatistics, ValveSettings,
};

use crate::{output, robot};

/// Arguments of `softplan simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Robot description (`.toml`); default: the shipped robots/bellows_arm.toml.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Reference joint trajectory: the planner's JSON, a plain JSON `{"t": [..], "q": [[..], ..]}`,
    /// CSV or a rosbag2 bag (as `softplan check` reads them). The reference pressures and rates
    /// are computed from the model, never read from the file.
    #[arg(long, conflicts_with = "step_to", required_unless_present = "step_to")]
    pub trajectory: Option<PathBuf>,
    /// File format of `--trajectory`: `json`, `csv`, `plan` or `rosbag`; default from the path.
    #[arg(long, requires = "trajectory")]
    pub format: Option<softplan_experiment::InputFormat>,
    /// The bag topic of `--trajectory` (default: its only JointTrajectory topic, else its only
    /// JointState topic).
    #[arg(long, requires = "trajectory")]
    pub topic: Option<String>,
    /// A step of joint angles instead [rad], comma separated (the paper's baseline).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub step_to: Option<Vec<f64>>,
    /// Start configuration of a step [rad], comma separated; default: all zero.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "step_to"
    )]
    pub step_from: Option<Vec<f64>>,
    /// Plant: `nominal`, `hardware-like`, `hardware-like-severe`, or a JSON file of plant
    /// settings.
    #[arg(long, default_value = "nominal")]
    pub plant: String,
    /// Seed of the hardware-like plant (overrides the preset's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Pressure dynamics: `lag`, `orifice` (switched PWM valves), `orifice-averaged`.
    #[arg(long, default_value = "lag")]
    pub valve: String,
    /// Outer controller, by its name in the registry (`softplan_experiment::controllers`):
    /// `default` (= `pid`: PID + lag-compensated feedforward), `paper-pid`,
    /// `feedforward-uncompensated`, or `mpc` (the closed-loop replanner of docs/closed-loop.md,
    /// tracking `--trajectory`).
    #[arg(long, default_value = "default")]
    pub controller: String,
    /// The replanner's settings block as JSON (`MpcSettings`, docs/closed-loop.md; absent
    /// fields keep their defaults); only with `--controller mpc`.
    #[arg(long)]
    pub mpc_settings: Option<PathBuf>,
    /// Integrator preset: `imex-guarded` (Verlet-IMEX with the energy guard, the default), `imex`
    /// (unguarded, faster), `imex-euler`, `rk4`, `rk4-fine`, `fast`.
    #[arg(long, default_value = "imex-guarded")]
    pub integrator: String,
    /// Hold at the final point after the reference ends [s].
    #[arg(long, default_value_t = 2.0)]
    pub settle: f64,
    /// Rate of the recorded time series [Hz].
    #[arg(long, default_value_t = 100.0)]
    pub output_rate_hz: f64,
    /// Full simulation settings as JSON (replaces every preset flag above; e.g. the `settings` of
    /// an earlier `simulation.json`, to replay it).
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Output directory; default `out/simulate`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the statistics and run summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Summary<'a> {
    robot: &'a str,
    valve_model: &'a str,
    plant: &'a str,
    controller: &'a str,
    statistics: &'a TrackingStatistics,
    summary: &'a RunSummary,
    perturbations: usize,
    files: Vec<String>,
}

fn plant_settings(name: &str, seed: Option<u64>) -> anyhow::Result<PlantSettings> {
    let mut s = if name.ends_with(".json") {
        let text = std::fs::read_to_string(name).with_context(|| format!("reading {name}"))?;
        serde_json::from_str(&text).with_context(|| format!("parsing plant settings {name}"))?
    } else {
        PlantSettings::preset(name)?
    };
    if let Some(seed) = seed {
        s.seed = seed;
    }
    Ok(s)
}

/// `--settings FILE`: bare settings, or an earlier run's `simulation.json` (its `settings`).
fn settings_file(path: &std::path::Path) -> anyhow::Result<SimulationSettings> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let inner = match value.get("settings") {
        Some(s) if value.get("series").is_some() => s.to_string(),
        _ => text,
    };
    Ok(SimulationSettings::from_json_str(
        &inner,
        &path.display().to_string(),
    )?)
}

/// The reference of `--trajectory FILE` (with the trajectory, for a controller that tracks it)
/// or of `--step-to` / `--step-from`.
fn reference_of_args(
    args: &SimulateArgs,
    arm: &dyn softplan_model::RobotModel,
) -> anyhow::Result<(Reference, Option<softplan_planner::Trajectory>)> {
    let nq = arm.nq();
    match (&args.trajectory, &args.step_to) {
        (Some(path), _) => {
            let input =
                softplan_experiment::read_trajectory(path, args.format, args.topic.as_deref(), arm)
                    .with_context(|| format!("reading trajectory {}", path.display()))?;
            let r = softplan_experiment::reference(&input.trajectory);
            Ok((r, Some(input.trajectory)))
        }
        (None, Some(to)) => {
            let from = args.step_from.clone().unwrap_or_else(|| vec![0.0; nq]);
            for (what, v) in [("--step-from", &from), ("--step-to", to)] {
                if v.len() != nq {
                    bail!(
                        "{what} has {} values; robot `{}` has {nq} coordinates",
                        v.len(),
                        arm.name()
                    );
                }
            }
            Ok((
                Reference::Step {
                    from,
                    to: to.clone(),
                },
                None,
            ))
        }
        (None, None) => bail!("give --trajectory FILE or --step-to q1,q2,..."),
    }
}

/// Run `softplan simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let arm = robot::load(args.robot.as_deref(), None)?;
    let controller = crate::experiment::controller(&args.controller, args.mpc_settings.as_deref())?;
    if args.mpc_settings.is_some() && controller.info().name != "mpc" {
        bail!("--mpc-settings configures the closed-loop replanner: add --controller mpc");
    }
    if controller.info().needs_target && args.trajectory.is_none() {
        bail!(
            "--controller {} tracks a planned trajectory: give --trajectory FILE",
            args.controller
        );
    }
    let (reference, planned) = reference_of_args(&args, arm.as_ref())?;
    let settings = match &args.settings {
        Some(path) => settings_file(path)?,
        None => SimulationSettings {
            integrator: IntegratorSettings::preset(&args.integrator)?,
            valve: ValveSettings::preset(&args.valve)?,
            plant: plant_settings(&args.plant, args.seed)?,
            controller: controller.settings(),
            settle_time_s: args.settle,
            output_rate_hz: args.output_rate_hz,
            ..SimulationSettings::default()
        },
    };
    let sim = Simulation::new(std::sync::Arc::clone(&arm), &reference, &settings)
        .context("preparing the simulation")?;
    let aim = match &planned {
        Some(traj) => Aim::Track(traj),
        None => Aim::Reference,
    };
    let mut outer = controller.build(&sim, &aim)?;
    let result = sim.run_with(outer.as_mut()).context("simulating")?;
    let out = args.out.unwrap_or_else(|| PathBuf::from("out/simulate"));
    let _lock = softplan_files::OutputLock::acquire(&out)?;
    let files = softplan_experiment::layout::write_simulation(&out, &result)
        .with_context(|| format!("writing results to {}", out.display()))?;
    let files: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    let (plant, controller) = if args.settings.is_some() {
        ("(settings file)", "(settings file)")
    } else {
        (args.plant.as_str(), args.controller.as_str())
    };
    if args.json {
        return output::json(&Summary {
            robot: &result.robot,
            valve_model: &result.valve_model,
            plant,
            controller,
            statistics: &result.statistics,
            summary: &result.summary,
            perturbations: result.perturbations.len(),
            files,
        });
    }
    print_text(&result, plant, controller, &files)
}

/// The run in words: the timing, the error tables, saturation, the controller's figures.
fn print_text(
    result: &softplan_sim::SimulationResult,
    plant: &str,
    controller: &str,
    files: &[String],
) -> anyhow::Result<()> {
    let s = &result.summary;
    output::line(format!(
        "simulated {:.2} s of `{}` ({} valves, {plant} plant, {controller} controller) in {:.2} s: {:.0}x real time",
        s.simulated_time,
        result.robot,
        result.valve_model,
        s.timing.wall_time_s,
        s.timing.realtime_factor
    ))?;
    let table = |label: &str, t: &softplan_sim::ErrorTable| -> anyhow::Result<()> {
        output::line(format!(
            "tip error [m], {label} ({:.2}-{:.2} s, {} samples):",
            t.t_start, t.t_end, t.samples
        ))?;
        output::line("            x        y        z    total")?;
        for (name, a) in [("mean", &t.mean), ("median", &t.median), ("max", &t.max)] {
            output::line(format!(
                "  {name:<7} {:.4}   {:.4}   {:.4}   {:.4}",
                a.x, a.y, a.z, a.total
            ))?;
        }
        Ok(())
    };
    if let Some(span) = &result.statistics.reference_span {
        table("during the reference", span)?;
    }
    table("whole run incl. settling", &result.statistics.overall)?;
    output::line(format!(
        "final tip error {:.4} m; reference pressures saturated at {:.1} % of joint ticks; {} perturbed parameters",
        result.statistics.final_error,
        100.0 * s.saturated_fraction,
        result.perturbations.len()
    ))?;
    if let Some(c) = &result.controller {
        output::line(format!(
            "{}: {} solves, median {:.2} ms, p99 {:.2} ms, max {:.2} ms; {} fell back to the previous solution",
            c.name,
            c.solves,
            c.solve_time_median_s * 1e3,
            c.solve_time_p99_s * 1e3,
            c.solve_time_max_s * 1e3,
            c.fallbacks
        ))?;
    }
    output::line(format!("wrote {}", files.join(", ")))?;
    Ok(())
}
