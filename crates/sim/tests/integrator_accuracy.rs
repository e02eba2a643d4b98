//! The default integrator (`imex-guarded`, energy-guarded Verlet-IMEX) and the unguarded `imex` against the `rk4-fine` reference on the paper's
//! planned line and circle (fixtures: the planner's output for the `paper-line` and
//! `paper-circle` presets, `tests/data/paper_*_plan.json`), closed loop, default controller and
//! valves, 2 s settle, nominal and hardware-like plants: the tip stays within 1e-4 m of the
//! reference over the whole run, and the tracking statistics agree to 1e-5 m. With
//! `--nocapture` it prints each deviation (the figures quoted in docs/simulation.md).
#![allow(clippy::print_stdout)]

use std::sync::Arc;

use softplan_model::SoftArm;
use softplan_sim::{
    IntegratorSettings, PlantSettings, Reference, ReferenceTrajectory, Simulation,
    SimulationResult, SimulationSettings,
};

fn reference(name: &str) -> Reference {
    let path = format!(
        "{}/tests/data/paper_{name}_plan.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    Reference::Trajectory(ReferenceTrajectory::from_json_str(&text, &path).unwrap())
}

fn run(reference: &Reference, plant: &str, integrator: &str) -> SimulationResult {
    let s = SimulationSettings {
        integrator: IntegratorSettings::preset(integrator).unwrap(),
        plant: PlantSettings::preset(plant).unwrap(),
        // Every joint tick recorded.
        output_rate_hz: 200.0,
        ..SimulationSettings::default()
    };
    Simulation::new(Arc::new(SoftArm::default_robot()), reference, &s)
        .unwrap()
        .run()
        .unwrap()
}

/// Largest tip distance between two runs over the whole recorded series \[m\].
fn max_tip_deviation(a: &SimulationResult, b: &SimulationResult) -> f64 {
    assert_eq!(a.series.t, b.series.t);
    let (ta, tb) = (&a.series.tip, &b.series.tip);
    assert_eq!(ta.len(), tb.len());
    (0..ta.len())
        .map(|k| {
            let (x, y) = (ta.row(k), tb.row(k));
            (0..3).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max)
}

fn check(name: &str) {
    let r = reference(name);
    for plant in ["nominal", "hardware-like"] {
        let fine = run(&r, plant, "rk4-fine");
        for preset in ["imex", "imex-guarded"] {
            let x = run(&r, plant, preset);
            let dev = max_tip_deviation(&x, &fine);
            println!("{name}, {plant} plant: {preset} vs rk4-fine, max tip deviation {dev:.3e} m");
            assert!(dev < 1e-4, "{name}/{plant}/{preset}: {dev:e} m");
            let s = &x.summary;
            assert_eq!(
                s.mass_matrix_evaluations + s.bias_evaluations,
                s.steps as u64 + 1,
                "{s:?}"
            );
            // One mass matrix (a forward-dynamics pass) per 5 ms (imex) or 10 ms (imex-guarded),
            // one bias pass per other millisecond.
            assert!(s.mass_matrix_evaluations <= s.steps as u64 / 5 + 2, "{s:?}");
            assert_eq!(
                x.settings.integrator,
                IntegratorSettings::preset(preset).unwrap()
            );
            if preset == "imex-guarded" {
                assert_eq!(x.settings.integrator, IntegratorSettings::default());
                assert!(
                    s.mass_matrix_evaluations <= s.steps as u64 / 10 + 2,
                    "{s:?}"
                );
            }
            let (a, b) = (&x.statistics.overall, &fine.statistics.overall);
            for (u, v) in [
                (a.mean.total, b.mean.total),
                (a.median.total, b.median.total),
                (a.max.total, b.max.total),
            ] {
                assert!((u - v).abs() < 1e-5, "{name}/{plant}: {a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn imex_is_within_1e4_m_of_rk4_fine_on_the_planned_line() {
    check("line");
}

#[test]
fn imex_is_within_1e4_m_of_rk4_fine_on_the_planned_circle() {
    check("circle");
}

#[test]
fn first_order_imex_euler_is_not_accurate_enough() {
    // The reason the default is second order: IMEX Euler misses the bound on the line by far.
    let r = reference("line");
    let fine = run(&r, "nominal", "rk4-fine");
    let x = run(&r, "nominal", "imex-euler");
    let dev = max_tip_deviation(&x, &fine);
    assert!(dev > 1e-3, "{dev:e}");
}
