//! The horizon's conformance suite (crocoddyl's idea: one list of models, every check on each):
//! on every robot of the list and every row layout, for every cost term and every constraint
//! kind,
//!
//! - the values against an independent derivation from the knot states ([`HorizonProblem::knots_at`]
//!   and the model's own algorithms at the stencil's samples),
//! - the cost gradient and the constraint Jacobians against central finite differences,
//! - the Gauss-Newton Hessian of each least-squares term against `2 J^T W J`, with the residual
//!   Jacobian `J` from central finite differences of the knot tips,
//! - the row counts per knot, and the receding-horizon warm-start shift.
//!
//! A term is isolated as the difference of two horizons that differ only in its weight (the
//! goal term alone has the smoothness weights zero).

use nalgebra::{DMatrix, DVector};
use softplan_model::{RobotModel, Segment, SoftArm, algorithms};
use softplan_optim::{
    Constraints, Cost, Domain, GaussNewtonHessian, Gradient, Jacobians, Problem, WarmStart,
};
use softplan_planner::horizon::{Component, KnotQuantity, KnotView, Residual, Residuals};
use softplan_planner::{
    CarriedState, CostSum, CostTerm, Goal, HorizonProblem, HorizonSettings, KnotState, PlanError,
    PlannerSettings, RateLimit, RowLayout, Scheme, Smoothness, StartState, Stencil, Tracking,
    Weights,
};

// ---------------------------------------------------------------------------------------------
// The robots and the row layouts.

/// Every robot the suite runs on: the default arm, the shipped three-chamber arm (four
/// coordinates, six chambers, a non-trivial allocation) and the default arm with its first
/// joint's chambers removed (two unactuated torque directions: the equality rows).
fn robots() -> Vec<(&'static str, SoftArm)> {
    let tri = SoftArm::from_path(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/tri_chamber_arm.toml"),
    )
    .unwrap();
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => j.chambers.clear(),
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    let passive = SoftArm::from_description(d, "<passive base>").unwrap();
    vec![
        ("default arm", SoftArm::default_robot()),
        ("tri-chamber arm", tri),
        ("passive base", passive),
    ]
}

/// One row layout: knot scheme, sub-steps, rate bound, merging, and where the rows sit (the
/// planner's knots, the replanner's samples).
#[derive(Clone, Copy, Debug)]
struct Layout {
    scheme: Scheme,
    substeps: usize,
    rate: RateLimit,
    merge: bool,
    rows: RowLayout,
}

fn layouts() -> Vec<Layout> {
    use RateLimit::{ConstantBox, Lag};
    use Scheme::{BackwardDifference, Bspline};
    let l = |scheme, substeps, rate, merge| Layout {
        scheme,
        substeps,
        rate,
        merge,
        rows: RowLayout::Knots,
    };
    let samples = |substeps, rate, merge| Layout {
        scheme: Bspline,
        substeps,
        rate,
        merge,
        rows: RowLayout::Samples,
    };
    vec![
        l(Bspline, 4, Lag, false),
        l(Bspline, 4, Lag, true),
        l(Bspline, 1, Lag, false),
        l(Bspline, 3, ConstantBox { rate_pa_s: None }, false),
        l(
            Bspline,
            2,
            ConstantBox {
                rate_pa_s: Some(4e5),
            },
            true,
        ),
        l(BackwardDifference, 1, Lag, false),
        l(
            BackwardDifference,
            1,
            ConstantBox {
                rate_pa_s: Some(5e5),
            },
            false,
        ),
        // The closed-loop replanner's rows (its horizon: B-spline, 2 samples, the lag bound).
        samples(2, Lag, false),
        samples(2, Lag, true),
        samples(3, ConstantBox { rate_pa_s: None }, false),
    ]
}

/// The layouts the cost-term and shift checks run on: the planner's default, merged rows, the
/// backward scheme, the replanner's.
fn some_layouts() -> Vec<Layout> {
    let all = layouts();
    vec![all[0], all[1], all[5], all[7]]
}

fn horizon_settings(layout: &Layout) -> HorizonSettings {
    HorizonSettings {
        knots: 3,
        dt_s: 0.1,
        scheme: layout.scheme,
        substeps: layout.substeps,
        rate_limit: layout.rate,
        rows: layout.rows,
        pressure_margin: MARGIN,
        merge_two_sided: layout.merge,
    }
}

const MARGIN: f64 = 0.02;

fn settings(layout: &Layout, weights: &str) -> PlannerSettings {
    PlannerSettings {
        scheme: layout.scheme,
        substeps: layout.substeps,
        rate_limit: layout.rate,
        merge_two_sided: Some(layout.merge),
        pressure_margin: MARGIN,
        // Written as a task file writes them, so the suite reads every spelling of the keys.
        weights: toml::from_str::<Weights>(weights).unwrap(),
        ..PlannerSettings::default()
    }
}

/// A moving state inside the joint limits (angles, velocities and accelerations away from rest
/// and from any symmetry), carried in the layout's scheme.
fn moving_state(robot: &SoftArm, scheme: Scheme, dt: f64) -> CarriedState {
    let nq = robot.nq();
    let lim = robot.limits();
    let q: Vec<f64> = (0..nq)
        .map(|i| {
            let (lo, hi) = (lim.lower[i].max(-1.0), lim.upper[i].min(1.0));
            lo + (hi - lo) * (0.5 + 0.15 * (1.3 * i as f64 + 0.4).sin())
        })
        .collect();
    let qd: Vec<f64> = (0..nq)
        .map(|i| 0.3 * (0.7 * i as f64 + 0.2).cos())
        .collect();
    let qdd: Vec<f64> = (0..nq)
        .map(|i| 0.4 * (0.9 * i as f64 + 1.1).sin())
        .collect();
    let st = StartState::new(robot, &q, &qd).unwrap();
    CarriedState {
        x: Stencil::carried_from_state(scheme, dt, &q, &qd, &qdd),
        q,
        p: st.p,
        tip: st.tip,
    }
}

const TARGET: [f64; 3] = [-0.1, 0.5, 0.45];
const FUTURE: [([f64; 3], f64); 2] = [([-0.2, 0.4, 0.4], 0.1), ([0.0, 0.5, 0.5], 0.05)];

/// A horizon of `robot` in `layout` with the planner's cost of `weights` (TOML), its moving
/// state and the target with two future way points: built by the planner's constructor for its
/// own rows, from the horizon settings and the planner's cost sum for the replanner's.
fn horizon<'m>(robot: &'m SoftArm, layout: &Layout, weights: &str) -> HorizonProblem<'m> {
    let s = settings(layout, weights);
    let state = moving_state(robot, layout.scheme, s.dt_s);
    let mut hp = match layout.rows {
        RowLayout::Knots => HorizonProblem::new(robot, &s, state).unwrap(),
        RowLayout::Samples => {
            let cost = CostSum::planner(&s.weights, robot.nq());
            let mut hp =
                HorizonProblem::with_terms(robot, &horizon_settings(layout), cost).unwrap();
            hp.set_state(state).unwrap();
            hp
        }
    };
    hp.set_target(TARGET, &FUTURE);
    hp
}

const ALL_TERMS: &str = "q = [5.0, 3.0, 4.0]\nh = [2.0, 6.0, 1.0]\nr = 10.0";

/// A design point away from the carried blocks (so every row and every term is non-trivial).
fn point(hp: &HorizonProblem<'_>) -> Vec<f64> {
    let nq = hp.nq();
    let x0 = hp.state().x[0].clone();
    (0..hp.dim())
        .map(|j| {
            let (k, i) = (j / nq, j % nq);
            x0[i] + 0.01 * (k as f64 + 1.0) * ((i * 7 + k * 3) % 5) as f64 - 0.02
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Finite differences.

const FD_STEP: f64 = 1e-6;

/// Central differences of a vector function of `x`: `n` columns of `m` rows, row-major `m x n`.
fn fd_jacobian(x: &[f64], m: usize, mut f: impl FnMut(&[f64], &mut [f64])) -> Vec<f64> {
    let n = x.len();
    let (mut fp, mut fm) = (vec![0.0; m], vec![0.0; m]);
    let mut jac = vec![0.0; m * n];
    let mut xp = x.to_vec();
    for j in 0..n {
        xp[j] = x[j] + FD_STEP;
        f(&xp, &mut fp);
        xp[j] = x[j] - FD_STEP;
        f(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * FD_STEP);
        }
    }
    jac
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / (1.0 + a.abs().max(b.abs()))
}

// ---------------------------------------------------------------------------------------------
// Row counts.

#[test]
fn row_counts_per_knot_follow_the_layout() {
    for (name, robot) in robots() {
        let nc = robot.pressure_actuation().unwrap().num_chambers();
        let ne = robot
            .pressure_actuation()
            .unwrap()
            .unactuated_directions()
            .len();
        for layout in layouts() {
            let hp = horizon(&robot, &layout, ALL_TERMS);
            let m = layout.substeps;
            let full = match layout.rows {
                RowLayout::Knots => 4 * nc + if m > 1 { 2 * nc * (m + 1) } else { 0 },
                RowLayout::Samples => 4 * nc * m,
            };
            let want = if layout.merge { full / 2 } else { full };
            assert_eq!(hp.substeps(), m);
            assert_eq!(hp.merged_rows(), layout.merge);
            assert_eq!(hp.row_layout(), layout.rows);
            assert_eq!(hp.rows_per_knot(), want, "{name} {layout:?}");
            assert_eq!(hp.num_ineq(), hp.knots() * want, "{name} {layout:?}");
            assert_eq!(hp.eq_rows_per_knot(), ne, "{name} {layout:?}");
            assert_eq!(hp.num_eq(), hp.knots() * ne, "{name} {layout:?}");
            assert_eq!(hp.dim(), hp.knots() * robot.nq());
            assert_eq!(hp.knots(), 3);
        }
        assert_eq!(name == "passive base", ne > 0, "{name}: {ne} directions");
    }
}

// ---------------------------------------------------------------------------------------------
// Constraint values from an independent derivation.

/// `(p_lo, p_hi, range, tau_p, box rate)` of chamber `c`.
fn chamber_bounds(robot: &SoftArm, layout: &Layout, c: usize) -> (f64, f64, f64, f64, f64) {
    let ch = &robot.pressure_actuation().unwrap().chambers()[c];
    let range = ch.p_max - ch.p_min;
    let rate = match layout.rate {
        RateLimit::ConstantBox { rate_pa_s } => {
            rate_pa_s.unwrap_or(range / ch.tau_p) * (1.0 - MARGIN)
        }
        RateLimit::Lag => f64::NAN,
    };
    (
        ch.p_min + MARGIN * range,
        ch.p_max - MARGIN * range,
        range,
        ch.tau_p,
        rate,
    )
}

/// The pressures at the points `0..=m` of segment `k` of `x` (point 0 is the previous knot, or
/// the carried pressure), from the stencil and the model's inverse dynamics directly, less the
/// horizon's pressure offset.
fn segment_pressures(
    robot: &SoftArm,
    layout: &Layout,
    dt: f64,
    (state, offset): (&CarriedState, &[f64]),
    x: &[f64],
    k: usize,
) -> Vec<Vec<f64>> {
    let nq = robot.nq();
    let m = layout.substeps;
    let mut data = robot.create_data();
    let block = |j: isize| -> Vec<f64> {
        if j < 0 {
            state.x[(-j - 1) as usize].clone()
        } else {
            x[j as usize * nq..(j as usize + 1) * nq].to_vec()
        }
    };
    let at = |seg: usize, u: f64, data: &mut softplan_model::Data| -> Vec<f64> {
        let st = Stencil::new(layout.scheme, dt, u);
        let (mut q, mut v, mut a) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        for s in 0..4 {
            let b = block(seg as isize - s as isize);
            for i in 0..nq {
                q[i] += st.cq[s] * b[i];
                v[i] += st.cv[s] * b[i];
                a[i] += st.ca[s] * b[i];
            }
        }
        let p = algorithms::pressures(robot, data, &q, &v, &a).unwrap();
        p.iter()
            .zip(offset)
            .map(|(p, o)| p - o)
            .collect::<Vec<f64>>()
    };
    let mut out = Vec::with_capacity(m + 1);
    out.push(if k == 0 {
        state.p.clone()
    } else {
        at(k - 1, 1.0, &mut data)
    });
    for j in 1..=m {
        out.push(at(k, j as f64 / m as f64, &mut data));
    }
    out
}

/// The derivative at point `j` (spacing `h`) of the polynomial through the up to five points
/// of `0..=m` nearest `j`, by solving its Vandermonde system.
fn poly_rate(values: &[f64], j: usize, h: f64) -> f64 {
    let m = values.len() - 1;
    let width = (m + 1).min(5);
    let first = j.saturating_sub(width / 2).min(m + 1 - width);
    let v = DMatrix::from_fn(width, width, |r, c| ((first + r) as f64 * h).powi(c as i32));
    let rhs = DVector::from_fn(width, |r, _| values[first + r]);
    let a = v.lu().solve(&rhs).unwrap();
    let xj = j as f64 * h;
    (1..width)
        .map(|p| p as f64 * a[p] * xj.powi(p as i32 - 1))
        .sum()
}

/// The upper and lower rate rows of chamber `c` at pressure `p` with rate `pd`.
fn rate_rows(robot: &SoftArm, layout: &Layout, c: usize, p: f64, pd: f64) -> (f64, f64) {
    let (lo, hi, range, tau, rate) = chamber_bounds(robot, layout, c);
    match layout.rate {
        RateLimit::Lag => {
            let u = p + tau * pd;
            ((u - hi) / range, (lo - u) / range)
        }
        RateLimit::ConstantBox { .. } => ((pd - rate) / rate, (-rate - pd) / rate),
    }
}

/// The upper and lower box rows of chamber `c` at pressure `p`.
fn box_rows(robot: &SoftArm, layout: &Layout, c: usize, p: f64) -> (f64, f64) {
    let (lo, hi, range, _, _) = chamber_bounds(robot, layout, c);
    ((p - hi) / range, (lo - p) / range)
}

/// The full (unmerged) inequality rows of `x`, derived from the knot states and the model.
fn expected_rows(
    robot: &SoftArm,
    layout: &Layout,
    hp: &mut HorizonProblem<'_>,
    x: &[f64],
) -> Vec<f64> {
    let dt = PlannerSettings::default().dt_s;
    let nc = hp.nc();
    let m = layout.substeps;
    let knots: Vec<KnotState> = hp.knots_at(x).unwrap();
    let state = hp.state().clone();
    let offset = hp.pressure_offset().to_vec();
    let mut rows = Vec::new();
    let push = |rows: &mut Vec<f64>, pairs: &[(f64, f64)]| {
        rows.extend(pairs.iter().map(|p| p.0));
        rows.extend(pairs.iter().map(|p| p.1));
    };
    for k in 0..hp.knots() {
        let seg = segment_pressures(robot, layout, dt, (&state, &offset), x, k);
        if layout.rows == RowLayout::Samples {
            // Every sample: its box, and its rate as the backward difference over dt / m.
            let h = dt / m as f64;
            for j in 1..=m {
                let bx: Vec<_> = (0..nc)
                    .map(|c| box_rows(robot, layout, c, seg[j][c]))
                    .collect();
                push(&mut rows, &bx);
                let rt: Vec<_> = (0..nc)
                    .map(|c| {
                        let pd = (seg[j][c] - seg[j - 1][c]) / h;
                        rate_rows(robot, layout, c, seg[j][c], pd)
                    })
                    .collect();
                push(&mut rows, &rt);
            }
            continue;
        }
        let p_prev = if k == 0 { &state.p } else { &knots[k - 1].p };
        let mut bx = Vec::new();
        let mut rt = Vec::new();
        for c in 0..nc {
            let p = knots[k].p[c];
            assert!(
                (p - seg[m][c]).abs() < 1e-9,
                "knot pressure {p} vs {}",
                seg[m][c]
            );
            let pd = (p - p_prev[c]) / dt;
            assert!(rel_err(pd, knots[k].p_dot[c]) < 1e-12);
            bx.push(box_rows(robot, layout, c, p));
            rt.push(rate_rows(robot, layout, c, p, pd));
        }
        push(&mut rows, &bx);
        push(&mut rows, &rt);
        if m > 1 {
            let h = dt / m as f64;
            for j in 0..=m {
                let sub: Vec<_> = (0..nc)
                    .map(|c| {
                        let series: Vec<f64> = seg.iter().map(|p| p[c]).collect();
                        rate_rows(robot, layout, c, series[j], poly_rate(&series, j, h))
                    })
                    .collect();
                push(&mut rows, &sub);
            }
        }
    }
    rows
}

#[test]
fn constraint_rows_match_an_independent_derivation() {
    for (name, robot) in robots() {
        let act = robot.pressure_actuation().unwrap();
        let dirs = act.unactuated_directions();
        for layout in layouts() {
            let mut hp = horizon(&robot, &layout, ALL_TERMS);
            let x = point(&hp);
            let mut g = vec![0.0; hp.num_ineq()];
            hp.ineq(&x, &mut g).unwrap();
            let full = expected_rows(&robot, &layout, &mut hp, &x);
            let nc = hp.nc();
            if layout.merge {
                // Row `b nc + c` is the larger side of the full rows `2 b nc + c`, `2 b nc + nc + c`.
                assert_eq!(g.len(), full.len() / 2);
                for (i, v) in g.iter().enumerate() {
                    let (b, c) = (i / nc, i % nc);
                    let want = full[2 * b * nc + c].max(full[2 * b * nc + nc + c]);
                    assert!(
                        (v - want).abs() < 1e-9,
                        "{name} {layout:?} merged row {i}: {v} vs {want}"
                    );
                }
            } else {
                assert_eq!(g.len(), full.len());
                for (i, (v, want)) in g.iter().zip(&full).enumerate() {
                    assert!(
                        (v - want).abs() < 1e-9,
                        "{name} {layout:?} row {i}: {v} vs {want}"
                    );
                }
            }
            // Equality rows: 1e3 W tau_k at every knot.
            let mut h = vec![0.0; hp.num_eq()];
            hp.eq(&x, &mut h).unwrap();
            let knots = hp.knots_at(&x).unwrap();
            let mut data = robot.create_data();
            let ne = dirs.len();
            for (k, kn) in knots.iter().enumerate() {
                let tau = algorithms::inverse_dynamics(&robot, &mut data, &kn.q, &kn.qd, &kn.qdd)
                    .unwrap();
                for (e, w) in dirs.iter().enumerate() {
                    let want: f64 = 1e3 * w.iter().zip(tau.iter()).map(|(a, b)| a * b).sum::<f64>();
                    let v = h[k * ne + e];
                    assert!(
                        (v - want).abs() < 1e-9 * (1.0 + want.abs()),
                        "{name} {layout:?} equality row {k}/{e}: {v} vs {want}"
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Constraint Jacobians against finite differences, kind by kind.

/// The kind of row `i` of a knot's block.
fn row_kind(i: usize, nc: usize, merged: bool, layout: RowLayout) -> &'static str {
    let box_rows = if merged { nc } else { 2 * nc };
    if layout == RowLayout::Samples {
        // Per sample: the box rows, then the rate rows.
        return if i % (2 * box_rows) < box_rows {
            "pressure box"
        } else {
            "sample rate"
        };
    }
    if i < box_rows {
        "pressure box"
    } else if i < 2 * box_rows {
        "knot rate"
    } else {
        "sub-step rate"
    }
}

#[test]
fn constraint_jacobians_match_finite_differences_for_every_kind() {
    for (name, robot) in robots() {
        for layout in layouts() {
            let mut hp = horizon(&robot, &layout, ALL_TERMS);
            let x = point(&hp);
            let (n, mi, me) = (hp.dim(), hp.num_ineq(), hp.num_eq());
            let (nc, rows) = (hp.nc(), hp.rows_per_knot());
            let mut jac = vec![0.0; mi * n];
            hp.ineq_jacobian(&x, &mut jac).unwrap();
            let fd = fd_jacobian(&x, mi, |x, g| hp.ineq(x, g).unwrap());
            // A merged row is not differentiable where its two sides are equal: rows within
            // the step's reach of that kink are left out.
            let kink: Vec<bool> = if layout.merge {
                let mut u = layout;
                u.merge = false;
                let mut full_hp = horizon(&robot, &u, ALL_TERMS);
                let full = expected_rows(&robot, &u, &mut full_hp, &x);
                (0..mi)
                    .map(|i| {
                        let (b, c) = (i / nc, i % nc);
                        (full[2 * b * nc + c] - full[2 * b * nc + nc + c]).abs() < 1e-3
                    })
                    .collect()
            } else {
                vec![false; mi]
            };
            let mut worst: std::collections::BTreeMap<&str, (f64, usize)> = Default::default();
            for i in 0..mi {
                if kink[i] {
                    continue;
                }
                let kind = row_kind(i % rows, nc, layout.merge, layout.rows);
                let e = (0..n)
                    .map(|j| rel_err(jac[i * n + j], fd[i * n + j]))
                    .fold(0.0, f64::max);
                let w = worst.entry(kind).or_insert((0.0, 0));
                w.0 = w.0.max(e);
                w.1 += 1;
            }
            let mut kinds = vec!["pressure box"];
            match layout.rows {
                RowLayout::Knots => {
                    kinds.push("knot rate");
                    if layout.substeps > 1 {
                        kinds.push("sub-step rate");
                    }
                }
                RowLayout::Samples => kinds.push("sample rate"),
            }
            for kind in kinds {
                let (e, count) = worst.get(kind).copied().unwrap_or((0.0, 0));
                assert!(count > 0, "{name} {layout:?}: no {kind} rows checked");
                assert!(e < 1e-5, "{name} {layout:?} {kind} Jacobian error {e:e}");
            }
            if me > 0 {
                let mut jh = vec![0.0; me * n];
                hp.eq_jacobian(&x, &mut jh).unwrap();
                let fdh = fd_jacobian(&x, me, |x, h| hp.eq(x, h).unwrap());
                // The rows are in mN m: scale the error by the row's size.
                let e = jh
                    .iter()
                    .zip(&fdh)
                    .map(|(a, b)| (a - b).abs() / (1e3 + a.abs()))
                    .fold(0.0, f64::max);
                assert!(e < 1e-6, "{name} {layout:?} equality Jacobian error {e:e}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Cost terms.

/// A cost term of today's horizon: its weights (TOML) and the weights of the horizon it is
/// measured against (the same without it).
struct Term {
    name: &'static str,
    with: &'static str,
    without: Option<&'static str>,
}

const WQ: [f64; 3] = [5.0, 3.0, 4.0];
const WH: [f64; 3] = [2.0, 6.0, 1.0];
const WR: f64 = 10.0;

fn terms() -> [Term; 3] {
    [
        Term {
            name: "goal and way points",
            with: "q = [5.0, 3.0, 4.0]\nh = 0.0\nr = 0.0",
            without: None,
        },
        Term {
            name: "Cartesian smoothness",
            with: "q = [5.0, 3.0, 4.0]\nh = [2.0, 6.0, 1.0]\nr = 0.0",
            without: Some("q = [5.0, 3.0, 4.0]\nh = 0.0\nr = 0.0"),
        },
        Term {
            name: "joint smoothness",
            with: "q = [5.0, 3.0, 4.0]\nh = 0.0\nr = 10.0",
            without: Some("q = [5.0, 3.0, 4.0]\nh = 0.0\nr = 0.0"),
        },
    ]
}

/// The term's residuals `(r, w)` at `x`, from the knot tips and the design blocks.
fn residuals(term: &str, hp: &mut HorizonProblem<'_>, x: &[f64]) -> Vec<(f64, f64)> {
    let tips: Vec<[f64; 3]> = hp.knots_at(x).unwrap().iter().map(|k| k.tip).collect();
    let state = hp.state().clone();
    let nq = hp.nq();
    let mut out = Vec::new();
    for k in 0..hp.knots() {
        match term {
            "goal and way points" => {
                for d in 0..3 {
                    out.push((tips[k][d] - TARGET[d], WQ[d]));
                    for (wp, w) in FUTURE {
                        out.push((tips[k][d] - wp[d], w * WQ[d]));
                    }
                }
            }
            "Cartesian smoothness" => {
                let prev = if k == 0 { state.tip } else { tips[k - 1] };
                for d in 0..3 {
                    out.push((tips[k][d] - prev[d], WH[d]));
                }
            }
            "joint smoothness" => {
                for i in 0..nq {
                    let prev = if k == 0 {
                        state.x[0][i]
                    } else {
                        x[(k - 1) * nq + i]
                    };
                    out.push((x[k * nq + i] - prev, WR));
                }
            }
            _ => unreachable!(),
        }
    }
    out
}

/// Cost, gradient and Gauss-Newton Hessian of a horizon at `x`.
fn derivatives(hp: &mut HorizonProblem<'_>, x: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
    let n = hp.dim();
    let f = hp.cost(x).unwrap();
    let mut g = vec![0.0; n];
    hp.gradient(x, &mut g).unwrap();
    let mut h = vec![0.0; n * n];
    hp.gauss_newton_hessian(x, &mut h).unwrap();
    (f, g, h)
}

#[test]
fn every_cost_term_has_its_value_gradient_and_gauss_newton_hessian() {
    for (name, robot) in robots() {
        for layout in layouts() {
            for term in terms() {
                let mut a = horizon(&robot, &layout, term.with);
                let mut b = term.without.map(|w| horizon(&robot, &layout, w));
                let x = point(&a);
                let n = a.dim();
                let (fa, ga, ha) = derivatives(&mut a, &x);
                let (fb, gb, hb) = match b.as_mut() {
                    Some(b) => derivatives(b, &x),
                    None => (0.0, vec![0.0; n], vec![0.0; n * n]),
                };
                let f = fa - fb;
                let what = format!("{name} {layout:?} {}", term.name);

                // The value is sum w r^2 over the term's residuals.
                let res = residuals(term.name, &mut a, &x);
                let want: f64 = res.iter().map(|(r, w)| w * r * r).sum();
                assert!(rel_err(f, want) < 1e-10, "{what}: cost {f} vs {want}");
                assert!(want > 1e-6, "{what}: the term is not exercised ({want})");

                // The gradient against central differences of the cost.
                let fd = fd_jacobian(&x, 1, |x, out| {
                    out[0] = a.cost(x).unwrap() - b.as_mut().map_or(0.0, |b| b.cost(x).unwrap());
                });
                for j in 0..n {
                    let g = ga[j] - gb[j];
                    assert!(
                        rel_err(g, fd[j]) < 1e-6,
                        "{what}: gradient {j}: {g} vs {}",
                        fd[j]
                    );
                }

                // The Gauss-Newton Hessian is 2 J^T W J with J the residuals' Jacobian.
                let nr = res.len();
                let jr = fd_jacobian(&x, nr, |x, out| {
                    for (o, (r, _)) in out.iter_mut().zip(residuals(term.name, &mut a, x)) {
                        *o = r;
                    }
                });
                let mut worst: f64 = 0.0;
                let scale = ha.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
                for i in 0..n {
                    for j in 0..n {
                        let want: f64 = (0..nr)
                            .map(|r| 2.0 * res[r].1 * jr[r * n + i] * jr[r * n + j])
                            .sum();
                        let got = ha[i * n + j] - hb[i * n + j];
                        worst = worst.max((got - want).abs() / (1.0 + scale));
                    }
                }
                assert!(worst < 1e-6, "{what}: Gauss-Newton Hessian error {worst:e}");
            }
        }
    }
}

#[test]
fn the_whole_cost_is_the_sum_of_its_terms_and_one_model_pass_serves_a_point() {
    for (name, robot) in robots() {
        let layout = layouts()[0];
        let mut all = horizon(&robot, &layout, ALL_TERMS);
        let x = point(&all);
        let f = all.cost(&x).unwrap();
        let sum: f64 = terms()
            .iter()
            .map(|t| {
                let mut a = horizon(&robot, &layout, t.with);
                let fa = a.cost(&x).unwrap();
                let fb = t
                    .without
                    .map_or(0.0, |w| horizon(&robot, &layout, w).cost(&x).unwrap());
                fa - fb
            })
            .sum();
        assert!(rel_err(f, sum) < 1e-12, "{name}: {f} vs {sum}");
        // Cost, constraints and all derivatives at one point share one model pass.
        let (n, mi, me) = (all.dim(), all.num_ineq(), all.num_eq());
        let (mut g, mut h) = (vec![0.0; mi], vec![0.0; me]);
        let (mut grad, mut jg, mut jh) = (vec![0.0; n], vec![0.0; mi * n], vec![0.0; me * n]);
        let mut hess = vec![0.0; n * n];
        let before = all.model_evaluations();
        all.evaluate_derivatives(&x, &mut grad, &mut jg, &mut jh)
            .unwrap();
        all.evaluate(&x, &mut g, &mut h).unwrap();
        all.gauss_newton_hessian(&x, &mut hess).unwrap();
        assert_eq!(all.model_evaluations() - before, 1, "{name}");
    }
}

// ---------------------------------------------------------------------------------------------
// The warm-start shift.

#[test]
fn the_warm_start_shift_moves_every_block_one_knot_and_keeps_the_knots() {
    for (name, robot) in robots() {
        for layout in some_layouts() {
            let mut hp = horizon(&robot, &layout, ALL_TERMS);
            let (nq, nk, rows, ne) = (
                hp.nq(),
                hp.knots(),
                hp.rows_per_knot(),
                hp.eq_rows_per_knot(),
            );
            // The held start repeats X_{-1}, clamped into the bounds.
            let hold = hp.hold_start();
            let (lo, hi) = hp.bounds();
            for j in 0..hp.dim() {
                let want = hp.state().x[0][j % nq].clamp(lo[j], hi[j]);
                assert_eq!(hold[j], want, "{name}: held start {j}");
            }
            let mut opt =
                softplan_optim::create("sqp", &PlannerSettings::default().solver_settings).unwrap();
            let start = WarmStart::new(point(&hp));
            let report = opt.solve(&mut hp, &start, None).unwrap();
            let x = report.x.clone();
            let before = hp.knots_at(&x).unwrap();
            let (next, first) = hp.advance(&x).unwrap();
            assert_eq!(first, before[0]);
            assert_eq!(next.x[0], x[..nq].to_vec());
            assert_eq!(next.q, first.q);
            assert_eq!(next.p, first.p);
            assert_eq!(next.tip, first.tip);
            let old_state = hp.state().clone();
            assert_eq!(next.x[1], old_state.x[0]);
            assert_eq!(next.x[2], old_state.x[1]);
            hp.set_state(next).unwrap();
            let w = hp.shifted_warm_start(&report);
            // Blocks one knot forward, the last repeated, clamped.
            let (lo, hi) = hp.bounds();
            for k in 0..nk {
                let src = (k + 1).min(nk - 1);
                for i in 0..nq {
                    let want = x[src * nq + i].clamp(lo[k * nq + i], hi[k * nq + i]);
                    assert_eq!(w.x[k * nq + i], want, "{name} {layout:?}: block {k}");
                }
            }
            // Multipliers one knot forward, the last knot's repeated.
            let lam = report
                .multipliers_ineq
                .as_ref()
                .expect("sqp gives multipliers");
            let lw = w.multipliers_ineq.as_ref().unwrap();
            assert_eq!(lw.len(), nk * rows);
            for k in 0..nk {
                let src = (k + 1).min(nk - 1);
                assert_eq!(
                    lw[k * rows..(k + 1) * rows],
                    lam[src * rows..(src + 1) * rows]
                );
            }
            if ne > 0 {
                let mu = report
                    .multipliers_eq
                    .as_ref()
                    .expect("sqp gives multipliers");
                let mw = w.multipliers_eq.as_ref().unwrap();
                for k in 0..nk {
                    let src = (k + 1).min(nk - 1);
                    assert_eq!(mw[k * ne..(k + 1) * ne], mu[src * ne..(src + 1) * ne]);
                }
            }
            // The shifted point reproduces the old knots 1.. (all but the repeated last).
            let after = hp.knots_at(&w.x).unwrap();
            for k in 0..nk - 1 {
                let (a, b) = (&after[k], &before[k + 1]);
                let close = |u: &[f64], v: &[f64]| {
                    u.iter()
                        .zip(v)
                        .all(|(p, q)| (p - q).abs() <= 1e-9 * (1.0 + q.abs()))
                };
                assert!(
                    close(&a.q, &b.q) && close(&a.qd, &b.qd) && close(&a.qdd, &b.qdd),
                    "{name} {layout:?}: knot {k} state"
                );
                assert!(close(&a.p, &b.p), "{name} {layout:?}: knot {k} pressures");
                assert!(
                    close(&a.p_dot, &b.p_dot),
                    "{name} {layout:?}: knot {k} rates"
                );
                assert!(close(&a.tip, &b.tip), "{name} {layout:?}: knot {k} tip");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Every term alone, through `HorizonProblem::with_terms`: the shipped ones and two defined
// here (what a new term is: one `CostTerm` impl), which measure the accelerations and the
// differences of angles, velocities and accelerations.

/// `sum_k w |qdd_k|^2`: an acceleration effort (test-only term).
#[derive(Debug)]
struct Effort(f64);

impl CostTerm for Effort {
    fn name(&self) -> &'static str {
        "effort"
    }
    fn measures(&self, quantity: KnotQuantity) -> bool {
        quantity == KnotQuantity::Acceleration
    }
    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>) {
        out.push(Residual::of(knots.value(k, c), self.0));
    }
}

/// Differences of the angles, velocities and accelerations from knot to knot (test-only term;
/// the angles' first against the carried angles, the others from knot 1 on).
#[derive(Debug)]
struct Steps([f64; 3]);

impl CostTerm for Steps {
    fn name(&self) -> &'static str {
        "steps"
    }
    fn measures(&self, quantity: KnotQuantity) -> bool {
        matches!(
            quantity,
            KnotQuantity::Angle | KnotQuantity::Velocity | KnotQuantity::Acceleration
        )
    }
    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>) {
        let w = match c {
            Component::Angle(_) => self.0[0],
            Component::Velocity(_) => self.0[1],
            _ => self.0[2],
        };
        if let Some(prev) = knots.previous(k, c) {
            out.push(Residual::difference(knots.value(k, c) - prev, w));
        }
    }
}

/// The tracking targets of the suite: knot `k` aims near the carried angles, at a tip near the
/// target, at a small velocity.
fn set_tracking_targets(hp: &mut HorizonProblem<'_>) {
    let q0 = hp.state().q.clone();
    let t = hp.term_mut::<Tracking>().unwrap();
    for (k, r) in t.targets_mut().iter_mut().enumerate() {
        r.tip = [TARGET[0] + 0.01 * k as f64, TARGET[1], TARGET[2] - 0.02];
        for (i, q) in r.q.iter_mut().enumerate() {
            *q = q0[i] + 0.02 * (k as f64 + 1.0) - 0.01 * i as f64;
        }
        for (i, v) in r.qd.iter_mut().enumerate() {
            *v = 0.05 * (i as f64 - 1.0);
        }
    }
}

/// One term alone: its name, how to build it, and its residuals `(r, w)` from the knot states,
/// the design point and the carried state (the independent derivation).
type Independent = fn(&[KnotState], &[f64], &CarriedState, &HorizonProblem<'_>) -> Vec<(f64, f64)>;

/// A sum of one term.
fn alone(term: impl CostTerm) -> CostSum {
    let mut s = CostSum::new();
    s.add(term);
    s
}

fn lone_terms(nq: usize) -> Vec<(&'static str, CostSum, Independent)> {
    vec![
        ("goal", alone(Goal::new(WQ)), |kn, _, _, _| {
            let mut out = Vec::new();
            for k in kn {
                for d in 0..3 {
                    out.push((k.tip[d] - TARGET[d], WQ[d]));
                    for (wp, w) in FUTURE {
                        out.push((k.tip[d] - wp[d], w * WQ[d]));
                    }
                }
            }
            out
        }),
        (
            "cartesian-smoothness",
            alone(Smoothness::tip(WH)),
            |kn, _, st, _| {
                let mut out = Vec::new();
                for (k, kk) in kn.iter().enumerate() {
                    let prev = if k == 0 { st.tip } else { kn[k - 1].tip };
                    for d in 0..3 {
                        out.push((kk.tip[d] - prev[d], WH[d]));
                    }
                }
                out
            },
        ),
        (
            "joint-smoothness",
            alone(Smoothness::blocks(vec![WR; nq])),
            |kn, x, st, _| {
                let nq = st.q.len();
                let mut out = Vec::new();
                for k in 0..kn.len() {
                    for i in 0..nq {
                        let prev = if k == 0 {
                            st.x[0][i]
                        } else {
                            x[(k - 1) * nq + i]
                        };
                        out.push((x[k * nq + i] - prev, WR));
                    }
                }
                out
            },
        ),
        (
            "tracking",
            alone(Tracking::new(1e4, 1e2, 1.0, 3, nq)),
            |kn, _, _, hp| {
                let t = hp.cost_terms().get::<Tracking>().unwrap();
                let mut out = Vec::new();
                for (k, r) in t.targets().iter().enumerate() {
                    for d in 0..3 {
                        out.push((kn[k].tip[d] - r.tip[d], 1e4));
                    }
                    for i in 0..r.q.len() {
                        out.push((kn[k].q[i] - r.q[i], 1e2));
                    }
                    for i in 0..r.qd.len() {
                        out.push((kn[k].qd[i] - r.qd[i], 1.0));
                    }
                }
                out
            },
        ),
        ("effort", alone(Effort(0.5)), |kn, _, _, _| {
            kn.iter()
                .flat_map(|k| k.qdd.iter().map(|a| (*a, 0.5)))
                .collect()
        }),
        ("steps", alone(Steps([3.0, 0.2, 0.01])), |kn, _, st, _| {
            let mut out = Vec::new();
            for (k, kk) in kn.iter().enumerate() {
                let prev_q = if k == 0 { &st.q } else { &kn[k - 1].q };
                out.extend(kk.q.iter().zip(prev_q).map(|(a, b)| (a - b, 3.0)));
                if k > 0 {
                    out.extend(kk.qd.iter().zip(&kn[k - 1].qd).map(|(a, b)| (a - b, 0.2)));
                    out.extend(
                        kk.qdd
                            .iter()
                            .zip(&kn[k - 1].qdd)
                            .map(|(a, b)| (a - b, 0.01)),
                    );
                }
            }
            out
        }),
    ]
}

#[test]
fn every_term_alone_has_its_value_gradient_and_gauss_newton_hessian() {
    for (name, robot) in robots() {
        let nq = robot.nq();
        for layout in some_layouts() {
            for (term, cost, independent) in lone_terms(nq) {
                let what = format!("{name} {layout:?} {term}");
                let state = moving_state(&robot, layout.scheme, 0.1);
                let mut hp =
                    HorizonProblem::with_terms(&robot, &horizon_settings(&layout), cost).unwrap();
                hp.set_state(state).unwrap();
                assert_eq!(hp.cost_terms().names().collect::<Vec<_>>(), [term]);
                hp.set_target(TARGET, &FUTURE);
                if term == "tracking" {
                    set_tracking_targets(&mut hp);
                }
                let x = point(&hp);
                let n = hp.dim();
                let (f, grad, hess) = derivatives(&mut hp, &x);
                let res_at = |hp: &mut HorizonProblem<'_>, x: &[f64]| {
                    let kn = hp.knots_at(x).unwrap();
                    let st = hp.state().clone();
                    independent(&kn, x, &st, hp)
                };
                let res = res_at(&mut hp, &x);
                let want: f64 = res.iter().map(|(r, w)| w * r * r).sum();
                assert!(rel_err(f, want) < 1e-10, "{what}: cost {f} vs {want}");
                assert!(want > 1e-8, "{what}: the term is not exercised ({want})");
                let fd = fd_jacobian(&x, 1, |x, out| out[0] = hp.cost(x).unwrap());
                for j in 0..n {
                    assert!(
                        rel_err(grad[j], fd[j]) < 1e-6,
                        "{what}: gradient {j}: {} vs {}",
                        grad[j],
                        fd[j]
                    );
                }
                let nr = res.len();
                let jr = fd_jacobian(&x, nr, |x, out| {
                    for (o, (r, _)) in out.iter_mut().zip(res_at(&mut hp, x)) {
                        *o = r;
                    }
                });
                let scale = hess.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
                let mut worst: f64 = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        let want: f64 = (0..nr)
                            .map(|r| 2.0 * res[r].1 * jr[r * n + i] * jr[r * n + j])
                            .sum();
                        worst = worst.max((hess[i * n + j] - want).abs() / (1.0 + scale));
                    }
                }
                assert!(worst < 1e-6, "{what}: Gauss-Newton Hessian error {worst:e}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The pressure offset and the predicted state.

#[test]
fn the_pressure_offset_moves_every_pressure_and_no_derivative() {
    for (name, robot) in robots() {
        for layout in some_layouts() {
            let mut a = horizon(&robot, &layout, ALL_TERMS);
            let mut b = horizon(&robot, &layout, ALL_TERMS);
            let nc = b.nc();
            let offset: Vec<f64> = (0..nc).map(|c| 4e3 * (c as f64 - 1.5)).collect();
            b.set_pressure_offset(&offset).unwrap();
            assert_eq!(b.pressure_offset(), offset.as_slice());
            let x = point(&a);
            let (ka, kb) = (a.knots_at(&x).unwrap(), b.knots_at(&x).unwrap());
            for (u, v) in ka.iter().zip(&kb) {
                for c in 0..nc {
                    assert_eq!(v.p[c], u.p[c] - offset[c], "{name} {layout:?}");
                }
            }
            // The rows of the offset horizon are the independent derivation's with the offset.
            let mut g = vec![0.0; b.num_ineq()];
            b.ineq(&x, &mut g).unwrap();
            let mut full = expected_rows(&robot, &layout, &mut b, &x);
            if layout.merge {
                full = (0..g.len())
                    .map(|i| {
                        let (k, c) = (i / nc, i % nc);
                        full[2 * k * nc + c].max(full[2 * k * nc + nc + c])
                    })
                    .collect();
            }
            for (i, (v, w)) in g.iter().zip(&full).enumerate() {
                assert!(
                    (v - w).abs() < 1e-9,
                    "{name} {layout:?} row {i}: {v} vs {w}"
                );
            }
            // Cost and derivatives do not depend on it.
            let (n, mi) = (a.dim(), a.num_ineq());
            let (mut ja, mut jb) = (vec![0.0; mi * n], vec![0.0; mi * n]);
            a.ineq_jacobian(&x, &mut ja).unwrap();
            b.ineq_jacobian(&x, &mut jb).unwrap();
            if !layout.merge {
                assert_eq!(ja, jb, "{name} {layout:?}");
            }
            assert_eq!(derivatives(&mut a, &x), derivatives(&mut b, &x));
        }
    }
}

#[test]
fn a_predicted_state_is_carried_exactly_with_its_offset_pressures() {
    for (name, robot) in robots() {
        let layout = layouts()[7];
        let mut hp = horizon(&robot, &layout, ALL_TERMS);
        let nq = robot.nq();
        let q: Vec<f64> = (0..nq).map(|i| 0.1 - 0.03 * i as f64).collect();
        let qd: Vec<f64> = (0..nq).map(|i| 0.2 * (i as f64).cos()).collect();
        let qdd: Vec<f64> = (0..nq).map(|i| -0.3 + 0.1 * i as f64).collect();
        let offset: Vec<f64> = (0..hp.nc()).map(|c| 1e3 * c as f64).collect();
        hp.set_pressure_offset(&offset).unwrap();
        let x = point(&hp);
        let before = hp.knots_at(&x).unwrap();
        hp.set_state_from_prediction(&q, &qd, &qdd).unwrap();
        let st = hp.state().clone();
        assert_eq!(
            st.x,
            Stencil::carried_from_state(Scheme::Bspline, 0.1, &q, &qd, &qdd)
        );
        assert_eq!(st.q, q);
        let mut data = robot.create_data();
        let p = algorithms::pressures(&robot, &mut data, &q, &qd, &qdd).unwrap();
        for c in 0..hp.nc() {
            assert_eq!(st.p[c], p[c] - offset[c], "{name}");
        }
        let tip = algorithms::forward_kinematics(&robot, &mut data, &q).unwrap();
        assert_eq!(st.tip, [tip.position[0], tip.position[1], tip.position[2]]);
        // The carried blocks reproduce the state at the knot before the horizon.
        let kn = Stencil::new(Scheme::Bspline, 0.1, 1.0);
        for i in 0..nq {
            let at = |w: &[f64; 4]| (0..3).map(|s| w[s] * st.x[s][i]).sum::<f64>();
            assert!((at(&kn.cq) - q[i]).abs() < 1e-12);
            assert!((at(&kn.cv) - qd[i]).abs() < 1e-12);
            assert!((at(&kn.ca) - qdd[i]).abs() < 1e-9);
        }
        // The caches followed the new state.
        assert_ne!(hp.knots_at(&x).unwrap(), before, "{name}");
    }
}

#[test]
fn bad_offsets_and_predictions_are_refused_with_the_field() {
    let robot = SoftArm::default_robot();
    let mut hp = horizon(&robot, &layouts()[7], ALL_TERMS);
    let nc = hp.nc();
    let e = hp.set_pressure_offset(&vec![0.0; nc + 1]).unwrap_err();
    assert!(
        matches!(&e, PlanError::InvalidSetting { field, .. } if field == "pressure_offset"),
        "{e}"
    );
    let mut bad = vec![0.0; nc];
    bad[1] = f64::NAN;
    assert!(hp.set_pressure_offset(&bad).is_err());
    let e = hp
        .set_state_from_prediction(&[0.0; 5], &[0.0; 6], &[0.0; 6])
        .unwrap_err();
    assert!(
        matches!(&e, PlanError::InvalidSetting { field, .. } if field == "q"),
        "{e}"
    );
    let e = hp.knots_at(&[0.0; 3]).unwrap_err();
    assert!(
        matches!(&e, PlanError::InvalidSetting { field, .. } if field == "x"),
        "{e}"
    );
}
