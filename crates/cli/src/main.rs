//! The softplan command-line tool: robot models, solvers, planning, simulation and the paper's
//! experiments. Libraries never print; this binary does (results on stdout, progress on stderr).

use clap::{Parser, Subcommand};

mod cmd_compare;
mod cmd_export;
mod cmd_model;
mod cmd_plan;
mod cmd_plot;
mod cmd_retime;
mod cmd_simulate;
mod cmd_solvers;
mod cmd_view;
mod experiment;
mod output;
mod plot;
mod progress;
mod robot;

/// softplan: dynamically feasible trajectories for soft robots, proven in simulation.
#[derive(Debug, Parser)]
#[command(name = "softplan", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Inspect and evaluate a robot model (kinematics, dynamics, pressures, IK).
    #[command(subcommand)]
    Model(cmd_model::ModelCommand),
    /// Plan a dynamically feasible trajectory for a preset or a task file.
    Plan(cmd_plan::PlanArgs),
    /// Check a trajectory file against the robot's joint, pressure and pressure-rate limits.
    Check(cmd_plan::CheckArgs),
    /// Keep a trajectory's path and give it the fastest rest-to-rest time law within the
    /// pressure limits and the pressure-rate bound.
    Retime(cmd_retime::RetimeArgs),
    /// List every registered optimizer backend.
    Solvers(cmd_solvers::SolversArgs),
    /// Run one of the paper's experiments, or any task file, end to end (plan, simulate, report,
    /// plots).
    Experiment(experiment::ExperimentArgs),
    /// Draw the figures of a plan, simulation or experiment directory.
    Plot(cmd_plot::PlotArgs),
    /// Run every optimizer backend on one identical planning problem and compare.
    Compare(cmd_compare::CompareArgs),
    /// Execute a trajectory (or a joint step) through the control cascade on a simulated plant.
    Simulate(cmd_simulate::SimulateArgs),
    /// Export a plan or a simulation for ROS 2 (rosbag2 MCAP bag, JointTrajectory YAML) or
    /// numpy (NPZ).
    Export(cmd_export::ExportArgs),
    /// A 3-D view of the arm: one self-contained HTML page (and still images) of a robot file,
    /// a plan, a simulation or an experiment.
    View(cmd_view::ViewArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(c) => cmd_model::run(c),
        Command::Plan(a) => cmd_plan::run_plan(a),
        Command::Check(a) => cmd_plan::run_check(a),
        Command::Retime(a) => cmd_retime::run(a),
        Command::Solvers(a) => cmd_solvers::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Plot(a) => cmd_plot::run(a),
        Command::Compare(a) => cmd_compare::run(a),
        Command::Simulate(a) => cmd_simulate::run(a),
        Command::Export(a) => cmd_export::run(a),
        Command::View(a) => cmd_view::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {}", error_text(&e));
            }
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes on one line, each cause once: library errors that display their
/// source (`{path}: {source}`) also return it as their `source()`, and a cause already in the
/// text is not repeated.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}
