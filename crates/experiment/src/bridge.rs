//! The bridge from the planner's output to the simulator's input. The two crates do not know
//! each other; this is the one place that joins them (an `impl From<&Trajectory> for
//! ReferenceTrajectory` would have to live in one of them: Rust's orphan rule forbids it here).

use softplan_planner::Trajectory;
use softplan_sim::{Reference, ReferenceTrajectory};

/// The simulator's reference of a planned trajectory: its knots' times, angles, velocities and
/// accelerations, with the planned pressures, pressure rates and tips.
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

/// [`reference_of`] as a [`Reference`].
pub fn reference(traj: &Trajectory) -> Reference {
    Reference::Trajectory(reference_of(traj))
}

#[cfg(test)]
mod tests {
    use super::*;
    use softplan_model::SoftArm;
    use softplan_planner::Sampling;

    #[test]
    fn every_planned_field_reaches_the_reference() {
        let mut t = Trajectory::new(&SoftArm::default_robot(), Sampling::Knots);
        t.t = vec![0.0, 0.1];
        t.q = vec![vec![0.1], vec![0.2]];
        t.qd = vec![vec![1.0], vec![2.0]];
        t.qdd = vec![vec![3.0], vec![4.0]];
        t.pressures = vec![vec![5.0, 6.0], vec![7.0, 8.0]];
        t.p_dot = vec![vec![0.0, 0.0], vec![20.0, 20.0]];
        t.tip = vec![[0.0, 0.1, 0.2], [0.3, 0.4, 0.5]];
        let r = reference_of(&t);
        assert_eq!(r.t, t.t);
        assert_eq!(r.q, t.q);
        assert_eq!(r.qd, t.qd);
        assert_eq!(r.qdd.as_ref(), Some(&t.qdd));
        assert_eq!(r.pressures.as_ref(), Some(&t.pressures));
        assert_eq!(r.p_dot.as_ref(), Some(&t.p_dot));
        assert_eq!(r.tip.as_ref(), Some(&t.tip));
    }
}
