//! The tracking term of the closed-loop replanner: every knot against a reference state.

use super::{Component, CostTerm, KnotQuantity, KnotView, Residual, Residuals};

/// What one knot aims at.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingTarget {
    /// Tip position \[m\].
    pub tip: [f64; 3],
    /// Joint angles \[rad\].
    pub q: Vec<f64>,
    /// Joint velocities \[rad/s\].
    pub qd: Vec<f64>,
}

/// `sum_k w_tip |c_k - c_ref,k|^2 + w_q |q_k - q_ref,k|^2 + w_v |qd_k - qd_ref,k|^2`: the tip,
/// angles and velocities of every knot against that knot's [`TrackingTarget`]. Weights in
/// 1/m^2, 1/rad^2 and s^2/rad^2.
#[derive(Clone, Debug, PartialEq)]
pub struct Tracking {
    tip: f64,
    joint: f64,
    velocity: f64,
    targets: Vec<TrackingTarget>,
}

impl Tracking {
    /// The term for `knots` knots of `nq` coordinates with weights `tip`, `joint`,
    /// `velocity`; every target zero until set ([`Self::targets_mut`]).
    pub fn new(tip: f64, joint: f64, velocity: f64, knots: usize, nq: usize) -> Self {
        let zero = TrackingTarget {
            tip: [0.0; 3],
            q: vec![0.0; nq],
            qd: vec![0.0; nq],
        };
        Tracking {
            tip,
            joint,
            velocity,
            targets: vec![zero; knots],
        }
    }

    /// The knots' targets.
    pub fn targets(&self) -> &[TrackingTarget] {
        &self.targets
    }

    /// The knots' targets, to set in place.
    pub fn targets_mut(&mut self) -> &mut [TrackingTarget] {
        &mut self.targets
    }
}

impl CostTerm for Tracking {
    fn name(&self) -> &'static str {
        "tracking"
    }

    fn measures(&self, quantity: KnotQuantity) -> bool {
        matches!(
            quantity,
            KnotQuantity::Tip | KnotQuantity::Angle | KnotQuantity::Velocity
        )
    }

    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>) {
        let target = &self.targets[k];
        let v = knots.value(k, c);
        let r = match c {
            Component::Tip(d) => Residual::of(v - target.tip[d], self.tip),
            Component::Angle(i) => Residual::of(v - target.q[i], self.joint),
            Component::Velocity(i) => Residual::of(v - target.qd[i], self.velocity),
            Component::Acceleration(_) | Component::Block(_) => return,
        };
        out.push(r);
    }
}
