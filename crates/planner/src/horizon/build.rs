//! Building a horizon: the constants from the robot and the settings, the caches of the right
//! sizes, and the checks of what a caller hands in.

use softplan_model::RobotModel;

use super::cost::CostSum;
use super::{HorizonData, HorizonModel, HorizonProblem, Rate, rows};
use crate::error::PlanError;
use crate::settings::{HorizonSettings, PlannerSettings, RateLimit, RowLayout};
use crate::stencil::{CarriedState, Stencil};

/// A carried state of the right sizes, or the setting error naming the field.
pub(super) fn check_state(state: &CarriedState, nq: usize, nc: usize) -> Result<(), PlanError> {
    for (what, v, len) in [
        ("state.x[0]", &state.x[0], nq),
        ("state.x[1]", &state.x[1], nq),
        ("state.x[2]", &state.x[2], nq),
        ("state.q", &state.q, nq),
        ("state.p", &state.p, nc),
    ] {
        if v.len() != len {
            return Err(PlanError::setting(
                what,
                v.len(),
                &format!("needs {len} entries"),
            ));
        }
    }
    Ok(())
}

impl<'m> HorizonProblem<'m> {
    /// The planner's horizon (Eq. 2 with the planner's cost, [`CostSum::planner`]) for `model`
    /// (which must be pressure driven) from `settings` (validated here) and the carried `state`;
    /// two-sided rows are merged as `settings.merge_two_sided` says, or when the backend is
    /// derivative free. Call [`Self::set_target`] before solving.
    pub fn new(
        model: &'m dyn RobotModel,
        settings: &PlannerSettings,
        state: CarriedState,
    ) -> Result<Self, PlanError> {
        settings.validate(model.nq())?;
        Self::for_planner(model, settings, state)
    }

    /// [`Self::new`] for settings the caller has validated.
    pub(crate) fn for_planner(
        model: &'m dyn RobotModel,
        settings: &PlannerSettings,
        state: CarriedState,
    ) -> Result<Self, PlanError> {
        let cost = CostSum::planner(&settings.weights, model.nq());
        Self::build(model, &settings.horizon(), cost, state)
    }

    /// A horizon for `model` (which must be pressure driven) of the size, scheme and rows of
    /// `settings` (validated here), with the cost terms `cost`. Its carried state is zero: set
    /// it ([`Self::set_state`], [`Self::set_state_from_prediction`]) before solving.
    pub fn with_terms(
        model: &'m dyn RobotModel,
        settings: &HorizonSettings,
        cost: CostSum,
    ) -> Result<Self, PlanError> {
        settings.validate()?;
        let nc = model.pressure_actuation()?.num_chambers();
        Self::build(model, settings, cost, CarriedState::zeros(model.nq(), nc))
    }

    fn build(
        model: &'m dyn RobotModel,
        settings: &HorizonSettings,
        cost: CostSum,
        state: CarriedState,
    ) -> Result<Self, PlanError> {
        let constants = HorizonModel::new(model, settings)?;
        check_state(&state, constants.nq, constants.nc)?;
        Ok(HorizonProblem {
            data: HorizonData::new(&constants),
            offset: vec![0.0; constants.nc],
            model: constants,
            state,
            cost,
        })
    }
}

impl<'m> HorizonModel<'m> {
    /// The constants of a horizon of `model` as `s` says.
    fn new(model: &'m dyn RobotModel, s: &HorizonSettings) -> Result<Self, PlanError> {
        let nq = model.nq();
        let act = model.pressure_actuation()?;
        let nc = act.num_chambers();
        let (nk, m, dt) = (s.knots, s.substeps, s.dt_s);
        let n = nk * nq;
        let lim = model.limits();
        let mut lower = Vec::with_capacity(n);
        let mut upper = Vec::with_capacity(n);
        for _ in 0..nk {
            lower.extend_from_slice(&lim.lower);
            upper.extend_from_slice(&lim.upper);
        }
        let chambers = act.chambers();
        let mg = s.pressure_margin;
        let (p_lo, p_hi) = chambers.iter().map(|c| c.band(mg)).unzip();
        let rate = match s.rate_limit {
            RateLimit::Lag => Rate::Lag,
            RateLimit::ConstantBox { rate_pa_s } => Rate::Box(
                chambers
                    .iter()
                    .map(|c| rate_pa_s.unwrap_or(c.default_box_rate()) * (1.0 - mg))
                    .collect(),
            ),
        };
        let dirs = act.unactuated_directions();
        let ne = dirs.len();
        let (alloc, alloc_start) = allocation_pattern(act.allocation_matrix(), nq);
        Ok(HorizonModel {
            robot: model,
            chambers,
            nq,
            nc,
            nk,
            substeps: m,
            n,
            dt,
            scheme: s.scheme,
            stencils: (1..=m)
                .map(|j| Stencil::new(s.scheme, dt, j as f64 / m as f64))
                .collect(),
            lower,
            upper,
            rate,
            layout: s.rows,
            p_lo,
            p_hi,
            range: chambers.iter().map(|c| c.range()).collect(),
            merge: s.merge_two_sided,
            null: dirs.into_iter().flatten().collect(),
            ne,
            alloc,
            alloc_start,
            rate_st: match s.rows {
                RowLayout::Knots => (0..=m)
                    .map(|j| rows::rate_stencil(m, j, dt / m as f64))
                    .collect(),
                RowLayout::Samples => Vec::new(),
            },
        })
    }
}

impl HorizonData {
    /// The caches of a horizon with the constants `c`, every entry zero (the point `NaN`).
    fn new(c: &HorizonModel<'_>) -> Self {
        let (nq, nc, nk, n) = (c.nq, c.nc, c.nk, c.n);
        let ns = nk * c.substeps;
        let full_rows = nk * c.full_rows_per_knot();
        let features = nk * HorizonProblem::quantities_per_knot(nq);
        HorizonData {
            model: c.robot.create_data(),
            cx: vec![f64::NAN; n],
            values_ok: false,
            derivs_ok: false,
            q: vec![0.0; ns * nq],
            qd: vec![0.0; ns * nq],
            qdd: vec![0.0; ns * nq],
            p: vec![0.0; ns * nc],
            dp: vec![0.0; ns * nc * n],
            tips: vec![[0.0; 3]; nk],
            tip_jac: vec![0.0; nk * 3 * nq],
            dmat: vec![0.0; nq * nq],
            fgrad: vec![0.0; features],
            fdiag: vec![0.0; features],
            fcross: vec![0.0; features],
            kgrad: vec![0.0; n],
            khess: vec![0.0; n * n],
            gfull: vec![0.0; full_rows],
            jfull: if c.merge {
                vec![0.0; full_rows * n]
            } else {
                Vec::new()
            },
            eq: vec![0.0; nk * c.ne],
            deq: vec![0.0; nk * c.ne * n],
            evaluations: 0,
            eager: false,
            speculative: false,
        }
    }
}

/// The structural nonzeros `(coordinate, dp/dtau)` of the allocation `a` (`nc x nq`), chamber by
/// chamber, and where each chamber's start.
fn allocation_pattern(a: &nalgebra::DMatrix<f64>, nq: usize) -> (Vec<(usize, f64)>, Vec<usize>) {
    let mut alloc = Vec::new();
    let mut start = vec![0];
    for ch in 0..a.nrows() {
        alloc.extend((0..nq).map(|i| (i, a[(ch, i)])).filter(|&(_, v)| v != 0.0));
        start.push(alloc.len());
    }
    (alloc, start)
}
