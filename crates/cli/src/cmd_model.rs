//! `softplan model info | eval | ik`.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use softplan_model::algorithms::{
    bias, forward_kinematics, gravity, inverse_dynamics, mass_matrix,
};
use softplan_model::{IkSettings, RobotInfo, inverse_kinematics};
use softplan_planner::{StaticIkSettings, StaticSource, static_ik};

use crate::{output, robot};

/// `softplan model` subcommands.
#[derive(Debug, Subcommand)]
pub enum ModelCommand {
    /// DOF, joints, limits, masses and length of a robot.
    Info(InfoArgs),
    /// Kinematics and dynamics at one state (SI units, gravity from the description).
    Eval(EvalArgs),
    /// Inverse kinematics of the tip position at rest: within the joint limits and, for a
    /// pressure-driven robot, with static pressures inside the chamber limits (moved inwards by
    /// `--pressure-margin`).
    Ik(IkArgs),
}

/// Which robot.
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Robot description: `.toml` (soft arm) or `.urdf` (rigid chain). Default: the shipped
    /// robots/bellows_arm.toml.
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Tip link of a URDF chain (default: the last link).
    #[arg(long)]
    tip: Option<String>,
}

/// Arguments of `softplan model info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `softplan model eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Joint positions, comma separated [rad or m].
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    q: Vec<f64>,
    /// Joint velocities (default zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qd: Option<Vec<f64>>,
    /// Joint accelerations (default zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qdd: Option<Vec<f64>>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `softplan model ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Target tip position x,y,z [m] in the world frame.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    target: Vec<f64>,
    /// Number of IK seeds (the first is q = 0). For a pressure-driven robot, also the number of
    /// plain IK answers that seed the statically feasible search.
    #[arg(long, default_value_t = 8)]
    seeds: usize,
    /// Pressure-driven robots: keep the static pressures this fraction of each chamber's range
    /// inside its limits (the planner's `pressure_margin`).
    #[arg(long, default_value_t = softplan_planner::PlannerSettings::default().pressure_margin)]
    pressure_margin: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Run a `softplan model` subcommand.
pub fn run(cmd: ModelCommand) -> anyhow::Result<()> {
    match cmd {
        ModelCommand::Info(a) => info(a),
        ModelCommand::Eval(a) => eval(a),
        ModelCommand::Ik(a) => ik(a),
    }
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.robot.as_deref(), a.robot.tip.as_deref())?;
    let model = robot.as_ref();
    let info = RobotInfo::new(model)?;
    if a.json {
        return output::json(&info);
    }
    output::line(format!("robot        {}", info.name))?;
    output::line(format!(
        "dof          {}   ({} chain frames)",
        info.nq, info.frames
    ))?;
    output::line(format!(
        "moving mass  {:.3} kg   backbone length {:.4} m   tip at q=0 ({:.4}, {:.4}, {:.4}) m",
        info.total_mass_kg,
        info.backbone_length_m,
        info.tip_at_zero_m[0],
        info.tip_at_zero_m[1],
        info.tip_at_zero_m[2]
    ))?;
    output::line("coordinates  (limits in rad, deg)")?;
    for c in &info.coordinates {
        output::line(format!(
            "  {:<14} [{:>8.4}, {:>8.4}]  [{:>7.1}, {:>7.1}]",
            c.name,
            c.lower,
            c.upper,
            c.lower.to_degrees(),
            c.upper.to_degrees()
        ))?;
    }
    output::line("bodies (kg)")?;
    for b in &info.bodies {
        output::line(format!("  {:<14} {:.4}", b.name, b.mass_kg))?;
    }
    if !info.chambers.is_empty() {
        output::line("chambers     (pressures in kPa; torque per kPa on (u, v) in N m)")?;
        for c in &info.chambers {
            output::line(format!(
                "  {:<14} [{:>5.0}, {:>5.0}]  tau_p {:.2} s  ({:>7.4}, {:>7.4})",
                c.name,
                c.p_min_pa / 1e3,
                c.p_max_pa / 1e3,
                c.tau_p_s,
                c.torque_per_kpa_nm[0],
                c.torque_per_kpa_nm[1]
            ))?;
        }
    }
    if info.unactuated_directions.is_empty() {
        output::line("actuation    every coordinate is actuated (K_prs has full row rank)")?;
    } else {
        output::line(
            "unactuated   torque directions no pressures can produce (moved by the dynamics alone):",
        )?;
        for d in &info.unactuated_directions {
            let terms: Vec<String> = d
                .iter()
                .zip(model.coordinate_names())
                .filter(|(x, _)| x.abs() > 1e-9)
                .map(|(x, n)| {
                    if (x - 1.0).abs() < 1e-12 {
                        n.clone()
                    } else {
                        format!("{x:.3} {n}")
                    }
                })
                .collect();
            output::line(format!("  {}", terms.join(" + ")))?;
        }
    }
    Ok(())
}

#[derive(Serialize)]
struct Eval {
    robot: String,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tip_position: [f64; 3],
    tip_rotation: [[f64; 3]; 3],
    tau: Vec<f64>,
    gravity: Vec<f64>,
    bias: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pressures: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pressures_feasible: Option<bool>,
}

fn check_vec(name: &str, v: &[f64], n: usize) -> anyhow::Result<()> {
    if v.len() != n {
        bail!(
            "--{name} has {} values, the robot has {n} coordinates",
            v.len()
        );
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        bail!("--{name}[{i}] = {x} is not finite");
    }
    Ok(())
}

fn eval(a: EvalArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.robot.as_deref(), a.robot.tip.as_deref())?;
    let m = robot.as_ref();
    let n = m.nq();
    let qd = a.qd.unwrap_or_else(|| vec![0.0; n]);
    let qdd = a.qdd.unwrap_or_else(|| vec![0.0; n]);
    check_vec("q", &a.q, n)?;
    check_vec("qd", &qd, n)?;
    check_vec("qdd", &qdd, n)?;
    let mut d = m.create_data();
    let tip = forward_kinematics(m, &mut d, &a.q)?;
    let tau = inverse_dynamics(m, &mut d, &a.q, &qd, &qdd)?
        .as_slice()
        .to_vec();
    let g = gravity(m, &mut d, &a.q)?.as_slice().to_vec();
    let h = bias(m, &mut d, &a.q, &qd)?.as_slice().to_vec();
    let mm = mass_matrix(m, &mut d, &a.q)?;
    let mass: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| mm[(i, j)]).collect())
        .collect();
    let (pressures, feasible) = match m.actuation() {
        Some(act) => {
            let f = act.check(&tau);
            (Some(f.pressures), Some(f.feasible))
        }
        None => (None, None),
    };
    let out = Eval {
        robot: m.name().to_string(),
        q: a.q.clone(),
        qd,
        qdd,
        tip_position: [tip.position[0], tip.position[1], tip.position[2]],
        tip_rotation: [
            [
                tip.rotation[(0, 0)],
                tip.rotation[(0, 1)],
                tip.rotation[(0, 2)],
            ],
            [
                tip.rotation[(1, 0)],
                tip.rotation[(1, 1)],
                tip.rotation[(1, 2)],
            ],
            [
                tip.rotation[(2, 0)],
                tip.rotation[(2, 1)],
                tip.rotation[(2, 2)],
            ],
        ],
        tau,
        gravity: g,
        bias: h,
        mass_matrix: mass,
        pressures,
        pressures_feasible: feasible,
    };
    let bad = [
        ("tip_position", out.tip_position.to_vec()),
        ("tau", out.tau.clone()),
        ("gravity", out.gravity.clone()),
        ("bias", out.bias.clone()),
        ("mass_matrix", out.mass_matrix.concat()),
        ("pressures", out.pressures.clone().unwrap_or_default()),
    ]
    .into_iter()
    .find_map(|(name, v)| {
        v.iter()
            .position(|x| !x.is_finite())
            .map(|i| (name, i, v[i]))
    });
    if let Some((name, i, v)) = bad {
        bail!(
            "model eval produced a non-finite value: {name}[{i}] = {v} (at q = {:?})",
            a.q
        );
    }
    if a.json {
        return output::json(&out);
    }
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:>11.5}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    output::line(format!("robot         {}", out.robot))?;
    output::line(format!("tip_position  {} m", fmt(&out.tip_position)))?;
    for (i, r) in out.tip_rotation.iter().enumerate() {
        output::line(format!(
            "{}  {}",
            if i == 0 {
                "tip_rotation"
            } else {
                "            "
            },
            fmt(r)
        ))?;
    }
    output::line(format!(
        "tau           {}  (M qdd + C qd + G + K q + D qd)",
        fmt(&out.tau)
    ))?;
    output::line(format!("gravity       {}", fmt(&out.gravity)))?;
    output::line(format!("bias          {}  (C qd + G)", fmt(&out.bias)))?;
    for (i, r) in out.mass_matrix.iter().enumerate() {
        output::line(format!(
            "{}  {}",
            if i == 0 {
                "mass_matrix "
            } else {
                "            "
            },
            fmt(r)
        ))?;
    }
    if let Some(p) = &out.pressures {
        let kpa: Vec<f64> = p.iter().map(|x| x / 1e3).collect();
        output::line(format!(
            "pressures     {} kPa{}",
            fmt(&kpa),
            if out.pressures_feasible == Some(false) {
                "  (OUTSIDE the pressure limits)"
            } else {
                ""
            }
        ))?;
    }
    Ok(())
}

#[derive(Serialize)]
struct IkOut {
    /// `static-ik` (pressure-driven robots: statically feasible within the margin) or `ik`
    /// (plain IK within the joint limits, rigid robots).
    method: &'static str,
    q: Vec<f64>,
    q_deg: Vec<f64>,
    residual_m: f64,
    converged: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    seed_index: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    iterations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<StaticSource>,
    tip_position: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    static_pressures: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    static_pressures_feasible: Option<bool>,
    /// Smallest slack of the static pressures to `[p_min, p_max]` [Pa].
    #[serde(skip_serializing_if = "Option::is_none")]
    static_margin_pa: Option<f64>,
    /// The same as a fraction of the chamber's range.
    #[serde(skip_serializing_if = "Option::is_none")]
    static_margin_fraction: Option<f64>,
    /// The margin asked for (fraction of each range).
    #[serde(skip_serializing_if = "Option::is_none")]
    required_margin_fraction: Option<f64>,
}

fn ik(a: IkArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.robot.as_deref(), a.robot.tip.as_deref())?;
    let m = robot.as_ref();
    if a.target.len() != 3 {
        bail!("--target needs 3 values x,y,z, got {}", a.target.len());
    }
    let target = [a.target[0], a.target[1], a.target[2]];
    let mut d = m.create_data();
    let out = if m.pressure_actuation().is_ok() {
        let settings = StaticIkSettings {
            pressure_margin: a.pressure_margin,
            ik_seeds: a.seeds,
            ..StaticIkSettings::default()
        };
        let sol = static_ik(m, target, None, &settings)
            .context("inverse kinematics at rest within the pressure limits")?;
        let tip = forward_kinematics(m, &mut d, &sol.q)?;
        IkOut {
            method: "static-ik",
            q_deg: sol.q.iter().map(|x| x.to_degrees()).collect(),
            q: sol.q,
            residual_m: sol.tip_residual_m,
            converged: true,
            seed_index: None,
            iterations: None,
            source: Some(sol.source),
            tip_position: [tip.position[0], tip.position[1], tip.position[2]],
            static_pressures_feasible: Some(sol.margin.margin_pa >= 0.0),
            static_margin_pa: Some(sol.margin.margin_pa),
            static_margin_fraction: Some(sol.margin.margin_fraction),
            static_pressures: Some(sol.margin.pressures),
            required_margin_fraction: Some(a.pressure_margin),
        }
    } else {
        let settings = IkSettings {
            seeds: a.seeds,
            ..IkSettings::default()
        };
        let sol =
            inverse_kinematics(m, &mut d, target, None, &settings).context("inverse kinematics")?;
        let tip = forward_kinematics(m, &mut d, &sol.q)?;
        IkOut {
            method: "ik",
            q_deg: sol.q.iter().map(|x| x.to_degrees()).collect(),
            q: sol.q,
            residual_m: sol.residual,
            converged: sol.converged,
            seed_index: Some(sol.seed_index),
            iterations: Some(sol.iterations),
            source: None,
            tip_position: [tip.position[0], tip.position[1], tip.position[2]],
            static_pressures: None,
            static_pressures_feasible: None,
            static_margin_pa: None,
            static_margin_fraction: None,
            required_margin_fraction: None,
        }
    };
    if a.json {
        output::json(&out)?;
    } else {
        print_ik(&out)?;
    }
    if !out.converged {
        bail!(
            "inverse kinematics did not converge: the closest configuration found is {:.3e} m from the target",
            out.residual_m
        );
    }
    Ok(())
}

fn print_ik(out: &IkOut) -> anyhow::Result<()> {
    output::line(format!(
        "q          {}",
        out.q
            .iter()
            .map(|x| format!("{x:.6}"))
            .collect::<Vec<_>>()
            .join(",")
    ))?;
    output::line(format!(
        "q [deg]    {}",
        out.q_deg
            .iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    ))?;
    output::line(format!(
        "residual   {:.3e} m ({})",
        out.residual_m,
        if out.converged {
            "converged"
        } else {
            "NOT converged: closest reachable point"
        }
    ))?;
    if let Some(p) = &out.static_pressures {
        output::line(format!(
            "static p   {} kPa",
            p.iter()
                .map(|x| format!("{:.1}", x / 1e3))
                .collect::<Vec<_>>()
                .join(", ")
        ))?;
    }
    if let (Some(pa), Some(f), Some(req)) = (
        out.static_margin_pa,
        out.static_margin_fraction,
        out.required_margin_fraction,
    ) {
        output::line(format!(
            "margin     {:.1} kPa ({:.4} of the range; required {req})",
            pa / 1e3,
            f
        ))?;
    }
    Ok(())
}
