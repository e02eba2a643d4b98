use softplan_model::SoftArm;
use softplan_planner::{Planner, RetimeSettings, preset, retime, RateLimit};

#[test]
fn scratch() {
    let robot = SoftArm::default_robot();
    for name in ["paper-line", "paper-circle"] {
        let (start, task, settings) = preset(name).unwrap().resolve(&robot).unwrap();
        let plan = Planner::new(&robot, settings.clone()).unwrap().plan(&start, &task, None).unwrap();
        for rate in [None, Some(RateLimit::Lag), Some(RateLimit::ConstantBox{rate_pa_s: None})] {
            let s = RetimeSettings { rate_limit: rate, ..RetimeSettings::from_planner(&settings) };
            let t0 = std::time::Instant::now();
            let r = retime(&robot, &plan.trajectory, &s);
            let el = t0.elapsed().as_secs_f64();
            match r {
                Ok(r) => {
                    let sm = &r.summary;
                    println!("{name} {rate:?}: {:.1} ms T {:.4} (motion {:.4}, p-only {:.4}) n {} rate {:?} check {:?}", el*1e3, sm.duration_after_s, sm.motion_s, sm.pressure_only_s, sm.grid_intervals, sm.rate, sm.check);
                    let tt = &r.t; let dts: Vec<f64> = tt.windows(2).map(|w| w[1]-w[0]).collect();
                    let mx = dts.iter().cloned().fold(0.0, f64::max);
                    println!("  max grid dt {:.4} s; first dts {:?}", mx, &dts[..3]);
                    let fine = r.trajectory.check(&robot, &softplan_planner::CheckSettings{rate_limit: rate.unwrap_or(RateLimit::Lag), ..Default::default()}).unwrap();
                    for v in fine.violations.iter().take(4) { println!("  {v}"); }
                }
                Err(e) => println!("{name} {rate:?}: error {e}"),
            }
        }
    }
}
