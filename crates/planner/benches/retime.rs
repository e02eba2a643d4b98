//! Criterion benchmarks of the time-optimal retiming on a 1,000-knot path: the `paper-line` plan
//! resampled at 200 Hz (5 s, 1 001 samples), retimed with the pressure limits only and with the
//! lag bound (the default), beside the baseline of the same run, one `check_trajectory` of the
//! same 1 001-sample trajectory. After each criterion bench the fastest, 10th-percentile and
//! median wall time of single calls are printed (the load-robust figure on a shared machine), and
//! the ratio of the fastest retiming to the fastest check. Figures are recorded in
//! docs/planner.md ("Time-optimal retiming").
#![allow(clippy::print_stderr)]

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, Planner, RetimeSettings, preset, retime};

/// Per-call wall times of `f` over `calls` calls: fastest, 10th percentile and median [ms].
fn fastest(calls: usize, mut f: impl FnMut()) -> [f64; 3] {
    let mut t: Vec<f64> = (0..calls)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    [t[0], t[calls / 10], t[calls / 2]]
}

fn bench(c: &mut Criterion) {
    let robot = SoftArm::default_robot();
    let (start, task, settings) = preset("paper-line")
        .and_then(|f| f.resolve(&robot))
        .expect("paper-line resolves");
    let plan = Planner::new(&robot, settings.clone())
        .and_then(|p| p.plan(&start, &task, None))
        .expect("paper-line plans");
    let path = plan
        .trajectory
        .resample(&robot, 200.0)
        .expect("resample at 200 Hz");
    eprintln!("path: {} knots over {:.2} s", path.len(), path.duration());
    let cs = CheckSettings::default();
    let lag = RetimeSettings::from_planner(&settings);
    let pressure_only = RetimeSettings {
        rate_limit: None,
        ..lag.clone()
    };
    let mut group = c.benchmark_group("retime");
    group.sample_size(20);
    group.bench_function("check_trajectory (baseline)", |b| {
        b.iter(|| black_box(path.check(&robot, &cs).expect("check")))
    });
    let base = fastest(20, || {
        black_box(path.check(&robot, &cs).expect("check"));
    });
    eprintln!(
        "check_trajectory: fastest {:.3} ms, p10 {:.3} ms, median {:.3} ms",
        base[0], base[1], base[2]
    );
    for (label, s) in [("pressure-only", &pressure_only), ("lag", &lag)] {
        let r = retime(&robot, &path, s).expect("retime");
        eprintln!(
            "retime {label}: {:.3} s -> {:.3} s (motion {:.3} s), grid {} intervals, rate part {:?}, check {}",
            r.summary.duration_before_s,
            r.summary.duration_after_s,
            r.summary.motion_s,
            r.summary.grid_intervals,
            r.summary.rate,
            r.summary.check.feasible
        );
        group.bench_function(format!("retime {label}"), |b| {
            b.iter(|| black_box(retime(&robot, &path, s).expect("retime")))
        });
        let t = fastest(10, || {
            black_box(retime(&robot, &path, s).expect("retime"));
        });
        eprintln!(
            "retime {label}: fastest {:.3} ms, p10 {:.3} ms, median {:.3} ms; {:.1}x the check",
            t[0],
            t[1],
            t[2],
            t[0] / base[0]
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
