//! The default integrator (`imex`) against the `rk4-fine` reference on the paper's planned line
//! and circle (fixtures: the planner's output for the `paper-line` and `paper-circle` presets,
//! `tests/data/paper_*_plan.json`), closed loop, nominal plant, default controller, 2 s settle.

use std::sync::Arc;

use softplan_model::SoftArm;
use softplan_sim::{
    IntegratorSettings, PlantSettings, Reference, ReferenceTrajectory, Simulation,
    SimulationResult, SimulationSettings,
};

fn reference(name: &str) -> Reference {
    let path = format!("{}/tests/data/paper_{name}_plan.json", env!("CARGO_MANIFEST_DIR"));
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

#[test]
fn explore() {
    for name in ["line", "circle"] {
        let r = reference(name);
        for plant in ["nominal", "hardware-like"] {
            let fine = run(&r, plant, "rk4-fine");
            for integ in ["imex", "rk4", "fast"] {
                let x = run(&r, plant, integ);
                println!(
                    "{name} {plant} {integ}: max tip dev {:.3e} m; stats mean {:.4} med {:.4} max {:.4} (fine {:.4} {:.4} {:.4})",
                    max_tip_deviation(&x, &fine),
                    x.statistics.overall.mean.total,
                    x.statistics.overall.median.total,
                    x.statistics.overall.max.total,
                    fine.statistics.overall.mean.total,
                    fine.statistics.overall.median.total,
                    fine.statistics.overall.max.total,
                );
            }
        }
    }
}
