//! The fixed point of the replanner: on the nominal plant without noise, started on the plan, the
//! horizon's optimum is the plan itself, so the commands it sends are the default controller's
//! lag-compensated feedforward (what `JointPidController` adds to its PID), and it tracks at
//! least as well as the default controller. With the velocity filter's constant-velocity model
//! (no planned acceleration) the estimate lags the accelerating arm and the fixed point breaks:
//! that was the nominal gap of the first version.

#![allow(clippy::print_stderr)] // the measured figures, for the docs

mod common;

use softplan_mpc::{FilterSettings, MpcController, MpcSettings, Target, TrackReference};
use softplan_sim::{OuterController, PlantSettings, SimError, Simulation, TickInput};

/// Records the replanner's commands beside the default controller's feedforward.
struct Recorder<'a> {
    inner: MpcController<'a>,
    gap: Vec<f64>,
}

impl OuterController for Recorder<'_> {
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError> {
        self.inner.tick(input, p_ref)?;
        if let Some(ff) = input.p_ff {
            let g = p_ref
                .iter()
                .zip(ff)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            self.gap.push(g);
        }
        Ok(())
    }
}

/// The largest and the median command gap to the feedforward (after the first ticks, while the
/// plan moves) \[Pa\], and the run's median tip error \[m\].
fn run(mpc: &MpcSettings) -> (f64, f64, f64) {
    let traj = common::line();
    let sim = Simulation::new(
        common::arm(),
        &common::reference_of(traj),
        &common::settings(PlantSettings::nominal(), 0.0),
    )
    .unwrap();
    let model = sim.model().clone();
    let target = Target::Track(TrackReference::new(model.as_ref(), traj).unwrap());
    let mut rec = Recorder {
        inner: MpcController::new(model.as_ref(), mpc, target, 1.0).unwrap(),
        gap: Vec::new(),
    };
    let r = sim.run_with(&mut rec).unwrap();
    // Skip the first 0.2 s (the filter and observer start) and the last 0.5 s.
    let n = rec.gap.len();
    let mut g: Vec<f64> = rec.gap[40..n - 100].to_vec();
    g.sort_by(f64::total_cmp);
    let stats = r.statistics.reference_span.unwrap_or(r.statistics.overall);
    (g[g.len() / 2], g[g.len() - 1], stats.median.total)
}

#[test]
fn on_the_nominal_plant_the_replanner_sends_the_feedforward_of_the_plan() {
    let range = 310e3;
    // The exact lag inverse (the default over-compensates by 20 % for robustness).
    let exact = MpcSettings {
        lag_factor: 1.0,
        ..MpcSettings::default()
    };
    let (median, _max, tip) = run(&exact);
    eprintln!("planned acceleration: gap median {median:.0} Pa, tip median {tip:.2e} m");
    assert!(median < 1e-3 * range, "median gap {median} Pa");
    // The default controller tracks the nominal line with a median of about 1 mm.
    let default = {
        let sim = Simulation::new(
            common::arm(),
            &common::reference_of(common::line()),
            &common::settings(PlantSettings::nominal(), 0.0),
        )
        .unwrap();
        let r = sim.run().unwrap();
        r.statistics
            .reference_span
            .unwrap_or(r.statistics.overall)
            .median
            .total
    };
    assert!(tip <= default, "mpc {tip} m vs default {default} m");

    // The ingredient: a constant-velocity filter lags the arm and breaks the fixed point.
    let lagging = MpcSettings {
        filter: FilterSettings {
            planned_acceleration: false,
            ..FilterSettings::default()
        },
        ..exact.clone()
    };
    let (median_cv, _, tip_cv) = run(&lagging);
    eprintln!("constant velocity: gap median {median_cv:.0} Pa, tip median {tip_cv:.2e} m");
    assert!(median_cv > 3.0 * median, "{median_cv} vs {median}");
    assert!(tip_cv > 3.0 * tip, "{tip_cv} vs {tip}");

    // The default's 20 % over-compensation costs a little on the exact plant and stays better
    // than the default controller.
    let (median_d, _, tip_d) = run(&MpcSettings::default());
    eprintln!("lag factor 1.2: gap median {median_d:.0} Pa, tip median {tip_d:.2e} m");
    assert!(median_d > median, "{median_d} vs {median}");
    assert!(tip_d <= default, "mpc {tip_d} m vs default {default} m");
}
