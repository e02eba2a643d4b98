//! Analytic first-order derivatives of inverse dynamics, `d tau / d q`, `d tau / d qd` and
//! `d tau / d qdd = M`, in one forward and one backward sweep over the chain in world coordinates
//! (Carpentier & Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms", RSS 2018),
//! extended to constant-curvature sub-joints whose motion subspace `S(x)` and velocity-product
//! term `c_J = Sdot xd` depend on the sub-joint's own coordinates.
//!
//! # Formulation
//! All spatial quantities are world-frame (`[angular; linear]`, about the world origin): the
//! subspace columns `S_i` of frame `i`, its velocity `v_i`, acceleration `a_i` (gravity as a base
//! acceleration), inertia `I_i`, momentum `h_i = I_i v_i` and transmitted force `F_i`. A chain
//! direction is one column `c` of one (sub-)joint `j` (sub-joint coordinate `x_c`, its rate or
//! its acceleration). Moving `x_c` turns every frame `k >= j` rigidly with the twist `S_c`, so
//! every tangent of the recursion splits into that rigid turn plus a residual that is the *same*
//! for all `k >= j`:
//! ```text
//! dv_k = [q] S_c x v_k + dV,   da_k = [q] S_c x a_k + dA + dV x v_k,   k >= j
//! q   (d/dx_c):   dV = v_p x S_c + DvJ,   dA = a_p x S_c + v_p x dV + v_j x DvJ + DaJ + Dc
//! qd  (d/dxd_c):  dV = S_c,               dA = (v_p + v_j) x S_c + Dcd
//! qdd (d/dxdd_c): dV = 0,                 dA = S_c
//! ```
//! (`v_p`, `a_p` those of frame `j - 1`; `DvJ = R (dS/dx_c) xd`, `DaJ = R (dS/dx_c) xdd`,
//! `Dc = R dc_J/dx_c`, `Dcd = R dc_J/dxd_c` the sub-joint's own local terms brought to the world,
//! zero for revolute and prismatic joints). The rigid turn leaves `S_k^T F_k` unchanged, so with
//! the composite inertia `Y_i = sum_(k >= i) I_k` and the composite `B_i = sum_(k >= i) B_k`,
//! `B_k x = I_k (x x v_k) + x x* h_k + v_k x* I_k x` (the force tangent of a velocity residual):
//! ```text
//! d tau_i = S_i^T (Y_i dA + B_i dV)                                        frames i >= j
//! d tau_i = S_i^T (Y_j dA + B_j dV + [q] S_c x* F_j)                       frames i <  j
//!         + [q, i = j] (dS_i/dx_c)^T F_i                                   own subspace term
//! ```
//! `B_k` has only two non-zero 3x3 blocks, `B_k = [[Bs - [h_n]x, 0], [-2 [h_f]x, 0]]` with the
//! symmetric `Bs = [w]x Ib + ([w]x Ib)^T - l c^T - c l^T + 2 (c . l) 1` (`v_k = [w; l]`, `Ib` the
//! rotational inertia about the origin, `c` the first moment `m com`), so `Y_i` and `B_i` are 22
//! numbers accumulated backward. A coordinate of a soft joint moves its `N + 1` sub-joints with
//! fractions `alpha_j`; its derivative is `sum_j alpha_j d/dx_j` and its generalized force
//! `sum_i alpha_i S_i^T F_i`. Per (row coordinate `r`, direction coordinate `k`) pair: when every
//! frame of `k` is at or before every frame of `r`, the first line applies to all of them and the
//! pair costs two dot products of the row's accumulated `sum alpha_i Y_i S_i`,
//! `sum alpha_i B_i^T S_i` with the direction's `sum alpha_j dA`, `sum alpha_j dV`; when every
//! frame of `k` is after `r`'s, one dot product of `sum alpha_i S_i` with the direction's
//! accumulated second line. Only pairs whose frames interleave (the two coordinates of one soft
//! joint) are summed frame by frame in the backward sweep: at row frame `i`, `alpha_i S_i .` the
//! direction's second-line sum over the frames after `i`; at direction frame `j`,
//! `alpha_j (dA_j . sum_(i >= j) alpha_i Y_i S_i + dV_j . sum_(i >= j) alpha_i B_i^T S_i)`, the
//! row's accumulators at that point (first line, rows at or after `j`). The work is
//! O(frames) 6-vector operations plus O(nq^2) dot products, independent of the number of
//! directions per frame.
//!
//! # The constant-curvature local terms
//! `dS / dx` (both columns, both coordinates), `c_J = Sdot xd` and `d c_J / dx` of one sub-joint
//! come from one evaluation of that sub-joint's own motion subspace (the formulas of
//! [`crate::cc::cc_motion_subspace`], model-spec §1.4) on a second-order jet along the rate `xd`
//! (value, gradient `d/dx_k`, rate derivative `d/dt = xd . grad`, and its gradient): the gradient
//! is `dS / dx_k`, the rate derivative `Sdot`, its gradient `d Sdot / dx_k`, so
//! `d c_J / dx_k = sum_j (d Sdot_j / dx_k) xd_j`. Because `c_J = sum_jk (dS_j / dx_k) xd_k xd_j`
//! is bilinear in the rates, `c_J` and its rate derivatives follow from the first derivatives of
//! `S`: `d c_J / d xd_m = sum_j dS_j/dx_m xd_j + sum_k dS_m/dx_k xd_k`. The coefficient functions
//! of `w = phi^2` enter through `f(w), f'(w), f''(w)` from one `Dual2_64` evaluation of
//! [`CcCoefficients`], whose series branch is chosen on the real part, so all of this is exact
//! and smooth at `phi = 0`. The sub-joints of one soft joint take two distinct fractions, so each
//! soft joint costs at most two of these local evaluations (one per distinct `(joint, fraction)`
//! slot, fixed when the scratch is built, evaluated in place). Nothing else in the chain uses dual
//! numbers.

mod cc_local;
mod composite;

use self::cc_local::update_cc_terms;
use self::composite::{Composite, world_body};
use crate::chain::{Chain, JointKind};
use crate::kinematics::Workspace;
use crate::spatial::{
    Pose, V3, V6, add6, axpy6, cross_force, cross_motion, dot3, dot3p, dot6, dot6p, force_to_child,
    motion_to_parent, zero6,
};

/// How the frames of a direction coordinate `k` lie against those of a row coordinate `r`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Relation {
    /// Every frame of `k` is at or before every frame of `r`.
    Before,
    /// Every frame of `k` is after every frame of `r`.
    After,
    /// Interleaved (the two coordinates of one soft joint): summed frame by frame.
    Mixed,
}

/// The residual tangents of one frame's own directions (world frame): per kind (0: `d/dx`,
/// 1: `d/dxd`) and column, `dV` and `dA` (module docs).
#[derive(Clone, Copy, Debug)]
struct OwnTerms {
    /// World-frame subspace columns.
    s: [V6<f64>; 2],
    /// `dV[kind][col]`.
    dv: [[V6<f64>; 2]; 2],
    /// `dA[kind][col]`.
    da: [[V6<f64>; 2]; 2],
}

/// Scratch of [`rnea_derivatives`], sized for one chain: per-frame world-frame terms, the CC
/// local derivative terms, per-direction sums and per-row accumulators, and the (row, direction)
/// relations. Allocated once by [`crate::Data::new`].
#[derive(Clone, Debug)]
pub(crate) struct DerivScratch {
    /// Number of coordinates.
    n: usize,
    /// Per frame: the residual tangents of its own directions.
    own: Vec<OwnTerms>,
    /// Per frame: its body's world inertia and `B` operator (zero for massless frames).
    bodies: Vec<Composite>,
    /// Per frame: the slot of its CC local terms (`usize::MAX` for rigid joints). The sub-joints
    /// of one soft joint with the same fraction share a slot (same local coordinates).
    cc_slot: Vec<usize>,
    /// Per slot: its first frame (the sub-joint's coordinates, fraction and length are read from
    /// the chain at every call).
    slots: Vec<usize>,
    /// Per slot: `ds[k][j] = d S_j / d x_k` (local sub-joint coordinates).
    ds: Vec<[[V6<f64>; 2]; 2]>,
    /// Per slot: `d c_J / d(x_0, x_1, xd_0, xd_1)` (local sub-joint coordinates).
    dcj: Vec<[V6<f64>; 4]>,
    /// Per direction `d = kind * n + k` (kind 0: `q`, 1: `qd`, 2: `qdd`): `sum alpha_j dA`.
    full_a: Vec<V6<f64>>,
    /// Per direction: `sum alpha_j dV`.
    full_v: Vec<V6<f64>>,
    /// Per frame: the world-frame force of its body, `I a + v x* I v`.
    force: Vec<V6<f64>>,
    /// Per direction: `sum alpha_j (Y_j dA + B_j dV + [q] S_c x* F_j)` over the frames swept so
    /// far (all of them at the end).
    suf_t: Vec<V6<f64>>,
    /// Per row coordinate: `sum alpha_i Y_i S_i`.
    ry: Vec<V6<f64>>,
    /// Per row coordinate: `sum alpha_i (B_i^T S_i)` (angular part; the linear part is zero).
    rb: Vec<V3<f64>>,
    /// Per row coordinate: `sum alpha_i S_i`.
    rs: Vec<V6<f64>>,
    /// `rel[r * n + k]`: how direction coordinate `k` lies against row coordinate `r`.
    rel: Vec<Relation>,
    /// The direction coordinates interleaved with row coordinate `r`:
    /// `mixed[mixed_start[r]..mixed_start[r + 1]]`.
    mixed: Vec<usize>,
    mixed_start: Vec<usize>,
    /// `[d tau/d q, d tau/d qd, M]` being assembled, column-major `n x 3n`.
    out: Vec<f64>,
}

impl DerivScratch {
    pub(crate) fn new(chain: &Chain) -> Self {
        let n = chain.nq();
        let nf = chain.frames.len();
        let mut first = vec![usize::MAX; n];
        let mut last = vec![0; n];
        for (i, fr) in chain.frames.iter().enumerate() {
            if let Some(c) = fr.joint.coord() {
                for k in c..c + fr.joint.dofs() {
                    first[k] = first[k].min(i);
                    last[k] = last[k].max(i);
                }
            }
        }
        let mut rel = Vec::with_capacity(n * n);
        let mut mixed = Vec::new();
        let mut mixed_start = vec![0];
        for r in 0..n {
            for k in 0..n {
                let x = if first[k] == usize::MAX || first[r] == usize::MAX {
                    // A coordinate no joint moves (not a valid chain): no coupling.
                    Relation::After
                } else if last[k] <= first[r] {
                    Relation::Before
                } else if first[k] > last[r] {
                    Relation::After
                } else {
                    mixed.push(k);
                    Relation::Mixed
                };
                rel.push(x);
            }
            mixed_start.push(mixed.len());
        }
        let mut cc_slot = vec![usize::MAX; nf];
        let mut slots = Vec::new();
        let mut keys: Vec<(usize, f64, f64)> = Vec::new();
        for (i, fr) in chain.frames.iter().enumerate() {
            if let JointKind::ConstantCurvature {
                coord,
                fraction,
                length,
            } = &fr.joint
            {
                let key = (*coord, *fraction, *length);
                cc_slot[i] = match keys.iter().position(|x| *x == key) {
                    Some(k) => k,
                    None => {
                        keys.push(key);
                        slots.push(i);
                        slots.len() - 1
                    }
                };
            }
        }
        let ns = slots.len();
        let own = OwnTerms {
            s: [zero6(); 2],
            dv: [[zero6(); 2]; 2],
            da: [[zero6(); 2]; 2],
        };
        DerivScratch {
            n,
            own: vec![own; nf],
            bodies: vec![Composite::ZERO; nf],
            cc_slot,
            slots,
            ds: vec![[[zero6(); 2]; 2]; ns],
            dcj: vec![[zero6(); 4]; ns],
            full_a: vec![zero6(); 3 * n],
            full_v: vec![zero6(); 3 * n],
            force: vec![zero6(); nf],
            suf_t: vec![zero6(); 3 * n],
            ry: vec![zero6(); n],
            rb: vec![[0.0; 3]; n],
            rs: vec![zero6(); n],
            rel,
            mixed,
            mixed_start,
            out: vec![0.0; 3 * n * n],
        }
    }
}

/// The joint of a frame as `(first coordinate, number of coordinates, fraction)`.
#[inline]
fn joint_info(joint: &JointKind) -> (usize, usize, f64) {
    match joint {
        JointKind::Fixed => (0, 0, 1.0),
        JointKind::Revolute { coord, .. } | JointKind::Prismatic { coord, .. } => (*coord, 1, 1.0),
        JointKind::ConstantCurvature {
            coord, fraction, ..
        } => (*coord, 2, *fraction),
    }
}

/// The inverse dynamics `tau = M qdd + C qd + G` (gravity included; no passive terms) into `tau`
/// and its derivatives `d tau / d q`, `d tau / d qd` and `M = d tau / d qdd` into `dtau_dq`,
/// `dtau_dqd` and `mass` (column-major `nq x nq`), from a workspace that holds the kinematics at
/// `q` with world poses (`qd` is not needed there: the velocity-product terms come from the CC
/// local terms). The RNEA itself runs here, in world coordinates, as part of the sweeps.
/// Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_derivatives(
    chain: &Chain,
    ws: &Workspace<f64>,
    sc: &mut DerivScratch,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
    dtau_dq: &mut [f64],
    dtau_dqd: &mut [f64],
    mass: &mut [f64],
) {
    update_cc_terms(chain, sc, q, qd);
    for x in [&mut sc.full_a, &mut sc.full_v, &mut sc.suf_t] {
        x.iter_mut().for_each(|e| *e = zero6());
    }
    sc.ry.iter_mut().for_each(|e| *e = zero6());
    sc.rs.iter_mut().for_each(|e| *e = zero6());
    sc.rb.iter_mut().for_each(|e| *e = [0.0; 3]);
    sc.out.iter_mut().for_each(|e| *e = 0.0);
    tau.iter_mut().for_each(|e| *e = 0.0);

    forward_sweep(chain, ws, sc, qd, qdd);
    backward_sweep(chain, ws, sc, tau);
    pair_products(sc, dtau_dq, dtau_dqd, mass);
}

/// The forward sweep of [`rnea_derivatives`] (module docs).
fn forward_sweep(
    chain: &Chain,
    ws: &Workspace<f64>,
    sc: &mut DerivScratch,
    qd: &[f64],
    qdd: &[f64],
) {
    let nf = chain.frames.len();
    let g = &chain.root_accel;
    let a0 = motion_to_parent(&chain.base, &[0.0, 0.0, 0.0, g[0], g[1], g[2]]);
    // Forward sweep: world-frame subspaces, velocities, accelerations and body forces, the
    // residual tangents of every frame's own directions, and the bodies' world inertias.
    let mut vp = zero6();
    let mut ap = a0;
    for i in 0..nf {
        let fr = &chain.frames[i];
        let w = &ws.world[i];
        let (_, ndof, _) = joint_info(&fr.joint);
        let (v, a) = if ndof > 0 {
            frame_directions(sc, i, &fr.joint, w, &ws.s[i], vp, ap, qd, qdd)
        } else {
            (vp, ap)
        };
        if fr.body.mass != 0.0 {
            let b = world_body(&fr.body, w, &v);
            let h = [b.hn[0], b.hn[1], b.hn[2], b.hf[0], b.hf[1], b.hf[2]];
            sc.force[i] = add6(&b.y(&a), &cross_force(&v, &h));
            sc.bodies[i] = b;
        } else {
            sc.force[i] = zero6();
            sc.bodies[i] = Composite::ZERO;
        }
        vp = v;
        ap = a;
    }
}

/// One moving frame's step of the forward sweep (module docs): its world-frame subspace columns
/// (`s` in its own coordinates, `w` its world pose), its velocity and acceleration from the
/// parent's `vp`, `ap`, and the residual tangents of its own directions, which are also added to
/// the per-direction sums. Returns `(v, a)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn frame_directions(
    sc: &mut DerivScratch,
    i: usize,
    joint: &JointKind,
    w: &Pose<f64>,
    s: &[V6<f64>; 2],
    vp: V6<f64>,
    ap: V6<f64>,
    qd: &[f64],
    qdd: &[f64],
) -> (V6<f64>, V6<f64>) {
    let n = sc.n;
    let (c0, ndof, al) = joint_info(joint);
    let mut a = ap;
    let cc = matches!(joint, JointKind::ConstantCurvature { .. });
    let mut xd = [0.0; 2];
    let mut xdd = [0.0; 2];
    for col in 0..ndof {
        xd[col] = al * qd[c0 + col];
        xdd[col] = al * qdd[c0 + col];
    }
    // Rigid frames have no slot and read no CC terms.
    const NO_DS: [[V6<f64>; 2]; 2] = [[[0.0; 6]; 2]; 2];
    const NO_DCJ: [V6<f64>; 4] = [[0.0; 6]; 4];
    let (ds, dcj) = if cc {
        (&sc.ds[sc.cc_slot[i]], &sc.dcj[sc.cc_slot[i]])
    } else {
        (&NO_DS, &NO_DCJ)
    };
    let own = &mut sc.own[i];
    let mut vj = zero6();
    for col in 0..ndof {
        let sw = motion_to_parent(w, &s[col]);
        own.s[col] = sw;
        axpy6(&mut vj, xd[col], &sw);
        axpy6(&mut a, xdd[col], &sw);
    }
    let v = add6(&vp, &vj);
    // World-frame DvJ_c = R (dS/dx_c) xd per column, and c_J = sum_c xd_c DvJ_c (the
    // transform is linear, so c_J is summed in the world).
    let mut dvjw = [zero6(); 2];
    if cc {
        for c in 0..ndof {
            let mut b = zero6();
            for j in 0..ndof {
                axpy6(&mut b, xd[j], &ds[c][j]);
            }
            dvjw[c] = motion_to_parent(w, &b);
            axpy6(&mut a, xd[c], &dvjw[c]);
        }
    }
    a = add6(&a, &cross_motion(&v, &vj));
    let vpv = add6(&vp, &v);
    for col in 0..ndof {
        let sw = own.s[col];
        // d/dx_col
        let mut dv = cross_motion(&vp, &sw);
        let mut da = cross_motion(&ap, &sw);
        if cc {
            let mut e = dcj[col];
            for j in 0..ndof {
                axpy6(&mut e, xdd[j], &ds[col][j]);
            }
            let dvj = dvjw[col];
            let e = motion_to_parent(w, &e);
            dv = add6(&dv, &dvj);
            da = add6(&add6(&da, &cross_motion(&v, &dvj)), &e);
        }
        da = add6(&da, &cross_motion(&vp, &dv));
        own.dv[0][col] = dv;
        own.da[0][col] = da;
        // d/dxd_col
        let mut da = cross_motion(&vpv, &sw);
        if cc {
            da = add6(&da, &motion_to_parent(w, &dcj[2 + col]));
        }
        own.dv[1][col] = sw;
        own.da[1][col] = da;
        let k = c0 + col;
        for kind in 0..2 {
            axpy6(&mut sc.full_a[kind * n + k], al, &own.da[kind][col]);
            axpy6(&mut sc.full_v[kind * n + k], al, &own.dv[kind][col]);
        }
        axpy6(&mut sc.full_a[2 * n + k], al, &sw);
    }
    (v, a)
}

/// The backward sweep of [`rnea_derivatives`]: `tau`, the row accumulators, the interleaved pairs
/// and the per-direction sums.
fn backward_sweep(chain: &Chain, ws: &Workspace<f64>, sc: &mut DerivScratch, tau: &mut [f64]) {
    let n = sc.n;
    let nf = chain.frames.len();
    // Backward sweep: the transmitted forces and tau, composite Y_i and B_i; per row its
    // accumulated projections, the interleaved pairs frame by frame; per direction its sums over
    // the frames swept so far.
    // Read the own terms in place while the accumulators change (moving the Vec out and back
    // allocates nothing).
    let own_terms = std::mem::take(&mut sc.own);
    let mut comp = Composite::ZERO;
    let mut fw = zero6();
    for i in (0..nf).rev() {
        let fr = &chain.frames[i];
        comp.add(&sc.bodies[i]);
        fw = add6(&fw, &sc.force[i]);
        let (c0, ndof, al) = joint_info(&fr.joint);
        if ndof == 0 {
            continue;
        }
        let own = &own_terms[i];
        let mut ys = [zero6(); 2];
        for col in 0..ndof {
            let s = &own.s[col];
            ys[col] = comp.y(s);
            let ys = &ys[col];
            let bs = comp.bt(s);
            let r = c0 + col;
            tau[r] += al * dot6(s, &fw);
            axpy6(&mut sc.ry[r], al, ys);
            axpy6(&mut sc.rs[r], al, s);
            for e in 0..3 {
                sc.rb[r][e] += al * bs[e];
            }
            // Interleaved pairs, directions at frames after this one (`suf_t` holds them).
            for &k in &sc.mixed[sc.mixed_start[r]..sc.mixed_start[r + 1]] {
                for kind in 0..3 {
                    let d = kind * n + k;
                    sc.out[d * n + r] += al * dot6p(s, &sc.suf_t[d]);
                }
            }
        }
        if matches!(fr.joint, JointKind::ConstantCurvature { .. }) {
            // The sub-joint's own subspace turns with its coordinates: alpha^2 (dS_col/dx_c)^T F.
            let fb = force_to_child(&ws.world[i], &fw);
            let ds = &sc.ds[sc.cc_slot[i]];
            for c in 0..ndof {
                for col in 0..ndof {
                    sc.out[(c0 + c) * n + c0 + col] += al * al * dot6(&ds[c][col], &fb);
                }
            }
        }
        for c in 0..ndof {
            let k = c0 + c;
            for kind in 0..2 {
                let d = kind * n + k;
                let (dv, da) = (&own.dv[kind][c], &own.da[kind][c]);
                let mut t = comp.y_plus_b(da, dv);
                if kind == 0 {
                    t = add6(&t, &cross_force(&own.s[c], &fw));
                }
                axpy6(&mut sc.suf_t[d], al, &t);
                // Interleaved pairs, rows at this frame and after (`ry`, `rb` hold them).
                for &r in &sc.mixed[sc.mixed_start[k]..sc.mixed_start[k + 1]] {
                    sc.out[d * n + r] += al * (dot6p(da, &sc.ry[r]) + dot3p(&sc.rb[r], dv));
                }
            }
            let d = 2 * n + k;
            axpy6(&mut sc.suf_t[d], al, &ys[c]);
            // qdd directions: dA = S, no velocity residual.
            for &r in &sc.mixed[sc.mixed_start[k]..sc.mixed_start[k + 1]] {
                sc.out[d * n + r] += al * dot6p(&own.s[c], &sc.ry[r]);
            }
        }
    }
    sc.own = own_terms;
}

/// The (row, direction) pairs of [`rnea_derivatives`] whose frames do not interleave, and the
/// copy-out.
fn pair_products(
    sc: &mut DerivScratch,
    dtau_dq: &mut [f64],
    dtau_dqd: &mut [f64],
    mass: &mut [f64],
) {
    let n = sc.n;
    // The pairs whose frames do not interleave.
    for r in 0..n {
        for k in 0..n {
            match sc.rel[r * n + k] {
                Relation::Mixed => {}
                Relation::Before => {
                    for kind in 0..3 {
                        let d = kind * n + k;
                        let fv = &sc.full_v[d];
                        sc.out[d * n + r] += dot6(&sc.ry[r], &sc.full_a[d])
                            + dot3(&sc.rb[r], &[fv[0], fv[1], fv[2]]);
                    }
                }
                Relation::After => {
                    // M of these pairs is the transpose of the `Before` pair (k, r).
                    for kind in 0..2 {
                        let d = kind * n + k;
                        sc.out[d * n + r] += dot6(&sc.rs[r], &sc.suf_t[d]);
                    }
                }
            }
        }
    }
    dtau_dq.copy_from_slice(&sc.out[..n * n]);
    dtau_dqd.copy_from_slice(&sc.out[n * n..2 * n * n]);
    let m = &sc.out[2 * n * n..];
    for a in 0..n {
        for b in a..n {
            // Entry (a, b) is at m[b * n + a].
            let x = match sc.rel[a * n + b] {
                Relation::Before => m[b * n + a],
                Relation::After => m[a * n + b],
                Relation::Mixed => 0.5 * (m[b * n + a] + m[a * n + b]),
            };
            mass[b * n + a] = x;
            mass[a * n + b] = x;
        }
    }
}
