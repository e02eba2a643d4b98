//! The cost of a horizon as a sum of terms, after crocoddyl's `CostModelSum` of
//! `CostModelResidual`s.
//!
//! A term ([`CostTerm`]) gives weighted residuals of the *knot quantities* ([`Component`]): at
//! every knot `k` the tip position, the joint angles, velocities and accelerations, and the
//! design block `X_k`. Each residual `r` measures one component, at knot `k` and optionally the
//! same component at knot `k - 1` (a difference), with its derivatives `a = dr/dv_k` and
//! `b = dr/dv_{k-1}` ([`Residual`]). The sum ([`CostSum`]) is
//!
//! - the value `f = sum w r^2`,
//! - the gradient `2 sum w r (a dv_k/dx + b dv_{k-1}/dx)`, and
//! - the Gauss-Newton Hessian `2 sum w (a dv_k/dx + b dv_{k-1}/dx)^T (a dv_k/dx + b dv_{k-1}/dx)`,
//!
//! one formula for every term: the horizon maps the knot quantities to the design variables
//! (through the tip Jacobian and the knot stencil: `crate::horizon`'s `chain.rs`), so a term
//! never sees `x`'s layout. The residuals are summed knot by knot, and within a knot component
//! by component (every term's residuals on the tip's `x`, then on its `y`, ...), a fixed order
//! that makes the sum reproducible.
//!
//! Adding a term: one file here implementing [`CostTerm`] and its `mod`/`pub use` line below;
//! the planner's sum is [`CostSum::planner`], any other is built with [`CostSum::add`].

mod goal;
mod smoothness;
mod tracking;

use std::any::Any;
use std::fmt;

pub use goal::Goal;
pub use smoothness::Smoothness;
pub use tracking::{Tracking, TrackingTarget};

use crate::settings::Weights;
use crate::stencil::CarriedState;

/// What a residual measures: one component of a knot's quantities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// The tip position along axis `0..3` \[m\].
    Tip(usize),
    /// Joint angle `i` \[rad\].
    Angle(usize),
    /// Joint velocity `i` \[rad/s\].
    Velocity(usize),
    /// Joint acceleration `i` \[rad/s^2\].
    Acceleration(usize),
    /// Entry `i` of the knot's design block `X_k` \[rad\] (a knot angle or a B-spline control
    /// point).
    Block(usize),
}

/// The kind of a [`Component`] (what [`CostTerm::measures`] answers for).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KnotQuantity {
    /// [`Component::Tip`].
    Tip,
    /// [`Component::Angle`].
    Angle,
    /// [`Component::Velocity`].
    Velocity,
    /// [`Component::Acceleration`].
    Acceleration,
    /// [`Component::Block`].
    Block,
}

impl KnotQuantity {
    /// Every quantity, in the order the sum visits them within a knot.
    pub const ALL: [KnotQuantity; 5] = [
        KnotQuantity::Tip,
        KnotQuantity::Angle,
        KnotQuantity::Velocity,
        KnotQuantity::Acceleration,
        KnotQuantity::Block,
    ];

    /// Its components for `nq` coordinates.
    fn components(self, nq: usize) -> impl Iterator<Item = Component> {
        let len = if self == KnotQuantity::Tip { 3 } else { nq };
        (0..len).map(move |i| match self {
            KnotQuantity::Tip => Component::Tip(i),
            KnotQuantity::Angle => Component::Angle(i),
            KnotQuantity::Velocity => Component::Velocity(i),
            KnotQuantity::Acceleration => Component::Acceleration(i),
            KnotQuantity::Block => Component::Block(i),
        })
    }
}

impl Component {
    /// Its index within its quantity (the tip's axis, the coordinate).
    pub fn index(self) -> usize {
        match self {
            Component::Tip(i)
            | Component::Angle(i)
            | Component::Velocity(i)
            | Component::Acceleration(i)
            | Component::Block(i) => i,
        }
    }

    /// Its kind.
    pub fn quantity(self) -> KnotQuantity {
        match self {
            Component::Tip(_) => KnotQuantity::Tip,
            Component::Angle(_) => KnotQuantity::Angle,
            Component::Velocity(_) => KnotQuantity::Velocity,
            Component::Acceleration(_) => KnotQuantity::Acceleration,
            Component::Block(_) => KnotQuantity::Block,
        }
    }
}

/// One residual of a term on one component at knot `k`: it adds `weight * value^2` to the cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// The residual `r` (in the component's unit).
    pub value: f64,
    /// Its weight `w >= 0` (in 1/unit^2).
    pub weight: f64,
    /// `dr / dv_k`: its derivative with respect to the component at knot `k`.
    pub d_knot: f64,
    /// `dr / dv_{k-1}`: with respect to the same component at knot `k - 1` (0 for a residual of
    /// one knot; before the horizon the carried value is a constant).
    pub d_prev: f64,
}

impl Residual {
    /// `r = v_k - reference`: a residual of the knot's own value.
    pub fn of(value: f64, weight: f64) -> Self {
        Residual {
            value,
            weight,
            d_knot: 1.0,
            d_prev: 0.0,
        }
    }

    /// `r = v_k - v_{k-1}`: a difference of consecutive knots.
    pub fn difference(value: f64, weight: f64) -> Self {
        Residual {
            value,
            weight,
            d_knot: 1.0,
            d_prev: -1.0,
        }
    }
}

/// The knot quantities of the cached point, as the terms see them.
#[derive(Clone, Copy, Debug)]
pub struct KnotView<'a> {
    pub(crate) nq: usize,
    pub(crate) substeps: usize,
    pub(crate) tips: &'a [[f64; 3]],
    pub(crate) q: &'a [f64],
    pub(crate) qd: &'a [f64],
    pub(crate) qdd: &'a [f64],
    pub(crate) x: &'a [f64],
    pub(crate) state: &'a CarriedState,
}

impl KnotView<'_> {
    /// Knots of the horizon.
    pub fn knots(&self) -> usize {
        self.tips.len()
    }

    /// Coordinates per knot.
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// The value of component `c` at knot `k`.
    pub fn value(&self, k: usize, c: Component) -> f64 {
        let s = (k * self.substeps + self.substeps - 1) * self.nq;
        match c {
            Component::Tip(d) => self.tips[k][d],
            Component::Angle(i) => self.q[s + i],
            Component::Velocity(i) => self.qd[s + i],
            Component::Acceleration(i) => self.qdd[s + i],
            Component::Block(i) => self.x[k * self.nq + i],
        }
    }

    /// The value of component `c` at knot `k - 1`; before the horizon (`k = 0`) the carried
    /// state's (its tip, angles and `X_{-1}`), which carries no velocity or acceleration
    /// (`None`).
    pub fn previous(&self, k: usize, c: Component) -> Option<f64> {
        if k > 0 {
            return Some(self.value(k - 1, c));
        }
        match c {
            Component::Tip(d) => Some(self.state.tip[d]),
            Component::Angle(i) => Some(self.state.q[i]),
            Component::Block(i) => Some(self.state.x[0][i]),
            Component::Velocity(_) | Component::Acceleration(_) => None,
        }
    }
}

/// One row of the sum: a term's residual with the knot and component it measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Row {
    pub(crate) k: usize,
    pub(crate) component: Component,
    pub(crate) r: Residual,
}

/// Where a term puts its residuals of one knot and component.
#[derive(Debug)]
pub struct Residuals<'a> {
    rows: &'a mut Vec<Row>,
    k: usize,
    component: Component,
}

impl Residuals<'_> {
    /// Add one residual.
    #[inline]
    pub fn push(&mut self, r: Residual) {
        self.rows.push(Row {
            k: self.k,
            component: self.component,
            r,
        });
    }
}

/// One cost term of a horizon: weighted residuals of the knot quantities with their
/// derivatives (see the module docs). Terms hold their weights and targets; the horizon asks
/// them for residuals at every new point.
pub trait CostTerm: Any + fmt::Debug + Send + Sync {
    /// A short name (`"goal"`, `"tracking"`, ...).
    fn name(&self) -> &'static str;

    /// Whether the term has residuals on components of kind `quantity` (the sum asks it for
    /// those only).
    fn measures(&self, quantity: KnotQuantity) -> bool;

    /// Push the residuals of knot `k` on component `c` (of a kind it measures) into `out`.
    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>);
}

/// The sum of a horizon's cost terms and the residuals of the cached point (crocoddyl's
/// `CostModelSum`).
#[derive(Debug, Default)]
pub struct CostSum {
    terms: Vec<Box<dyn CostTerm>>,
    /// Which quantities each term measures (indexed as [`KnotQuantity::ALL`]).
    measures: Vec<[bool; 5]>,
    /// Which quantities some term measures.
    measured: [bool; 5],
    rows: Vec<Row>,
    rows_ok: bool,
}

impl CostSum {
    /// An empty sum (no cost: a feasibility problem).
    pub fn new() -> Self {
        Self::default()
    }

    /// The planner's cost, Eq. 2: the [`Goal`] with its way points (`Q`), the [`Smoothness`] of
    /// the tip (`H`) and of the design blocks (`R`, expanded to `nq` entries).
    pub fn planner(weights: &Weights, nq: usize) -> Self {
        let mut sum = Self::new();
        sum.add(Goal::new(weights.tip));
        sum.add(Smoothness::tip(weights.h));
        sum.add(Smoothness::blocks(weights.r_diag(nq)));
        sum
    }

    /// Add a term (after the others: the order of the sum within a component).
    pub fn add(&mut self, term: impl CostTerm) -> &mut Self {
        let measures = KnotQuantity::ALL.map(|q| term.measures(q));
        for (all, this) in self.measured.iter_mut().zip(measures) {
            *all |= this;
        }
        self.measures.push(measures);
        self.terms.push(Box::new(term));
        self.rows_ok = false;
        self
    }

    /// The terms' names, in order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.terms.iter().map(|t| t.name())
    }

    /// The first term of type `T`.
    pub fn get<T: CostTerm>(&self) -> Option<&T> {
        self.terms
            .iter()
            .find_map(|t| (t.as_ref() as &dyn Any).downcast_ref::<T>())
    }

    /// The first term of type `T`, to change its weights or targets.
    pub fn get_mut<T: CostTerm>(&mut self) -> Option<&mut T> {
        self.rows_ok = false;
        self.terms
            .iter_mut()
            .find_map(|t| (t.as_mut() as &mut dyn Any).downcast_mut::<T>())
    }

    /// Whether some term measures `quantity`.
    pub(crate) fn measures(&self, quantity: KnotQuantity) -> bool {
        self.measured[quantity as usize]
    }

    /// Forget the residuals (the point or a term changed).
    pub(crate) fn invalidate(&mut self) {
        self.rows_ok = false;
    }

    /// The residuals of the point `knots` shows, unless they are current.
    pub(crate) fn ensure_rows(&mut self, knots: &KnotView<'_>) {
        if self.rows_ok {
            return;
        }
        self.rows.clear();
        for k in 0..knots.knots() {
            for (qi, quantity) in KnotQuantity::ALL.into_iter().enumerate() {
                if !self.measured[qi] {
                    continue;
                }
                for component in quantity.components(knots.nq) {
                    for (term, measures) in self.terms.iter().zip(&self.measures) {
                        if measures[qi] {
                            let mut out = Residuals {
                                rows: &mut self.rows,
                                k,
                                component,
                            };
                            term.residuals(knots, k, component, &mut out);
                        }
                    }
                }
            }
        }
        self.rows_ok = true;
    }

    /// The residuals of the cached point, in the sum's order.
    pub(crate) fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// `sum w r^2` over the cached residuals.
    pub(crate) fn value(&self) -> f64 {
        let mut f = 0.0;
        for row in &self.rows {
            f += row.r.weight * row.r.value * row.r.value;
        }
        f
    }
}
