//! The goal term of Eq. 2: the tip's distance to the current way point, and to the way points
//! after it (the future terms), at every knot.

use super::{Component, CostTerm, KnotQuantity, KnotView, Residual, Residuals};

/// `sum_k (c_k - c_e)^T Q (c_k - c_e) + sum_f w_f (c_k - c_f)^T Q (c_k - c_f)`: the tip `c_k` at
/// every knot against the target `c_e` and the future way points `c_f` with their relative
/// weights `w_f`, `Q = diag(weights)` \[1/m^2\]. Residuals `c_k - c_e` (weight `Q_dd`) and
/// `c_k - c_f` (weight `w_f Q_dd`) per axis `d`.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    weights: [f64; 3],
    target: [f64; 3],
    future: Vec<([f64; 3], f64)>,
}

impl Goal {
    /// The term with `diag(Q) = weights` \[1/m^2\], aimed at the origin until
    /// [`Self::set_target`].
    pub fn new(weights: [f64; 3]) -> Self {
        Goal {
            weights,
            target: [0.0; 3],
            future: Vec::new(),
        }
    }

    /// Aim at `target` \[m\] with the future way points `(c_f, w_f)` (allocates only when there
    /// are more of them than ever before).
    pub fn set_target(&mut self, target: [f64; 3], future: &[([f64; 3], f64)]) {
        self.target = target;
        self.future.clear();
        self.future.extend_from_slice(future);
    }

    /// The target `c_e` \[m\].
    pub fn target(&self) -> [f64; 3] {
        self.target
    }

    /// The future way points with their relative weights.
    pub fn future(&self) -> &[([f64; 3], f64)] {
        &self.future
    }
}

impl CostTerm for Goal {
    fn name(&self) -> &'static str {
        "goal"
    }

    fn measures(&self, quantity: KnotQuantity) -> bool {
        quantity == KnotQuantity::Tip
    }

    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>) {
        let Component::Tip(d) = c else {
            return;
        };
        let c = knots.value(k, c);
        out.push(Residual::of(c - self.target[d], self.weights[d]));
        for (wp, w) in &self.future {
            out.push(Residual::of(c - wp[d], w * self.weights[d]));
        }
    }
}
