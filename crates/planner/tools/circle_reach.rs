//! Static reachability of the circle way points (IK at rest, static pressures).
#![allow(clippy::print_stdout)]
use softplan_model::SoftArm;
use softplan_planner::{Circle, StartState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = SoftArm::default_robot();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let normal = if args.len() >= 3 {
        [args[0], args[1], args[2]]
    } else {
        [0.0, 0.0, 1.0]
    };
    let start = [-0.288, 0.288, 0.288];
    // centre: start minus r along the "down" direction in the plane
    let down = if args.len() >= 6 {
        [args[3], args[4], args[5]]
    } else {
        [0.0, -1.0, 0.0]
    };
    let c = Circle {
        centre: [
            start[0] + 0.15 * down[0],
            start[1] + 0.15 * down[1],
            start[2] + 0.15 * down[2],
        ],
        radius_m: 0.15,
        normal,
        count: 16,
        start,
    };
    for p in c.points()? {
        match StartState::from_position(&robot, p) {
            Ok(s) => {
                let pmax = s.p.iter().cloned().fold(0.0, f64::max);
                let pmin = s.p.iter().cloned().fold(1e9, f64::min);
                println!(
                    "{:?}: ok, p in [{:.0}, {:.0}] q {:?}",
                    p.map(|x| (x * 1000.0).round() / 1000.0),
                    pmin,
                    pmax,
                    s.q.iter()
                        .map(|x| (x.to_degrees() * 10.0).round() / 10.0)
                        .collect::<Vec<_>>()
                );
            }
            Err(e) => println!("{:?}: {e}", p),
        }
    }
    Ok(())
}
