use softplan_model::SoftArm;
use softplan_planner::{Planner, RetimeSettings, preset, retime, BoundKind};

#[test]
fn scratch() {
    let robot = SoftArm::default_robot();
    for name in ["paper-circle", "paper-line"] {
        let (start, task, settings) = preset(name).unwrap().resolve(&robot).unwrap();
        let plan = Planner::new(&robot, settings.clone()).unwrap().plan(&start, &task, None).unwrap();
        for rate in [None] {
            let s = RetimeSettings { rate_limit: rate, ..RetimeSettings::from_planner(&settings) };
            let r = retime(&robot, &plan.trajectory, &s).unwrap();
            println!("{name}: T {} n {}", r.summary.motion_s, r.trajectory.len());
            let fine = r.trajectory.check(&robot, &Default::default()).unwrap();
            for v in fine.violations.iter().filter(|v| matches!(v.kind, BoundKind::PressureMax | BoundKind::PressureMin)).take(8) { println!("  {v}"); }
            // where in s
            let n = r.s.len();
            println!("  grid times: end {:.4}", r.t[n-1]);
            for (i, a) in r.active.iter().enumerate().filter(|(i,_)| *i < 3 || *i > n - 5) { println!("   {i} s {:.5} sd {:.4} t {:.4} {:?}", r.s[i], r.sd[i], r.t[i], a); }
        }
    }
}
