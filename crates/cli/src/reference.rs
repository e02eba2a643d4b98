//! The bridge from the planner's output to the simulator's input (the two crates do not depend
//! on each other; the CLI joins them).

use softplan_planner::Trajectory;
use softplan_sim::ReferenceTrajectory;

/// The simulator's reference from a planned trajectory.
pub fn reference_of(traj: &Trajectory) -> ReferenceTrajectory {
    ReferenceTrajectory {
        t: traj.t.clone(),
        q: traj.q.clone(),
        qd: traj.qd.clone(),
        qdd: Some(traj.qdd.clone()),
        pressures: Some(traj.pressures.clone()),
        p_dot: Some(traj.p_dot.clone()),
        tip: Some(traj.tip.clone()),
    }
}
