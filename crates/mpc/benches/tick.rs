//! Criterion benchmark of one closed-loop tick of the replanner (velocity filter, observer, one
//! warm-started horizon solve, the command), mid-way along the paper's line on the exact plan
//! state, beside a baseline measured in the same run: the planner's own warm-started horizon
//! solve (step 21 of `paper-line`, from the shifted step-20 solution). Figures and the machine
//! are in docs/closed-loop.md.
#![allow(clippy::print_stderr)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_model::{RobotModel, SoftArm};
use softplan_mpc::{MpcController, MpcSettings, Target, TrackReference};
use softplan_optim::WarmStart;
use softplan_planner::{Planner, Trajectory, preset};
use softplan_sim::{OuterController, TickInput};

/// Joint ticks before the timed window (0.5 s into the line) and the window's length.
const WARMUP: usize = 100;
const WINDOW: usize = 200;

fn tick_input<'a>(r: &'a Trajectory, j: usize, dt: f64) -> TickInput<'a> {
    TickInput {
        tick: j,
        t: j as f64 * dt,
        dt,
        q_meas: &r.q[j],
        p_meas: &r.pressures[j],
        q_ref: &r.q[j],
        qd_ref: &r.qd[j],
        p_ff: None,
        tip_ref: r.tip[j],
    }
}

fn controller<'m>(
    robot: &'m SoftArm,
    plan: &Trajectory,
    r: &Trajectory,
    dt: f64,
) -> MpcController<'m> {
    let target = Target::Track(TrackReference::new(robot, plan).unwrap());
    let mut c = MpcController::new(robot, &MpcSettings::default(), target, 1.0).unwrap();
    let mut p = vec![0.0; robot.pressure_actuation().unwrap().num_chambers()];
    for j in 0..WARMUP {
        c.tick(&tick_input(r, j, dt), &mut p).unwrap();
    }
    c
}

fn bench(c: &mut Criterion) {
    let robot = SoftArm::default_robot();
    let file = preset("paper-line").unwrap();
    let (start, task, settings) = file.resolve(&robot).unwrap();
    let planner = Planner::new(&robot, settings.clone()).unwrap();
    let plan = planner.plan(&start, &task, None).unwrap().trajectory;
    let dt = 0.005;
    let r = plan.resample(&robot, 1.0 / dt).unwrap();
    assert!(r.t.len() > WARMUP + WINDOW);
    let mut g = c.benchmark_group("mpc");
    g.sample_size(50);
    g.measurement_time(Duration::from_secs(5));

    // Baseline: the planner's warm horizon solve (as crates/planner/benches/plan.rs).
    let mut opt = softplan_optim::create("sqp", &settings.solver_settings).unwrap();
    let mut hp = planner.horizon_problem(&start, task.final_goal()).unwrap();
    let mut w = WarmStart::new(hp.hold_start());
    for _ in 0..20 {
        let rep = opt.solve(&mut hp, &w, None).unwrap();
        let next = hp.advance(&rep.x).unwrap().0;
        hp.set_state(next).unwrap();
        w = hp.shifted_warm_start(&rep);
    }
    g.bench_function("planner_horizon_solve_warm_step21", |b| {
        b.iter(|| {
            hp.set_target(task.final_goal(), &[]);
            black_box(opt.solve(&mut hp, &w, None).unwrap())
        })
    });

    // One replanner tick, warm, at ticks WARMUP .. WARMUP + WINDOW (then a fresh controller,
    // built and warmed untimed).
    let nc = robot.pressure_actuation().unwrap().num_chambers();
    g.bench_function("tick_warm", |b| {
        b.iter_custom(|iters| {
            let mut p = vec![0.0; nc];
            let mut total = Duration::ZERO;
            let mut ctl = controller(&robot, &plan, &r, dt);
            let mut j = WARMUP;
            for _ in 0..iters {
                if j == WARMUP + WINDOW {
                    ctl = controller(&robot, &plan, &r, dt);
                    j = WARMUP;
                }
                let input = tick_input(&r, j, dt);
                let t0 = Instant::now();
                ctl.tick(&input, &mut p).unwrap();
                total += t0.elapsed();
                black_box(&p);
                j += 1;
            }
            total
        })
    });
    let ctl = controller(&robot, &plan, &r, dt);
    eprintln!(
        "mpc: after {WARMUP} ticks on the plan: {} fallbacks, summary {:?}",
        ctl.fallbacks(),
        ctl.summary()
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
