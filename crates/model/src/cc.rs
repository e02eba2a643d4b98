//! The constant-curvature (CC) joint of model-spec §1: the non-singular transform, centre of mass,
//! motion subspace and velocity-product term, generic over the scalar.
//!
//! Configuration `(u, v)`: the non-zero components of the rotation vector `(u, v, 0)` from the
//! bottom plate to the top plate; `phi = sqrt(u^2 + v^2)`. `u > 0` bends the tip toward -y,
//! `v > 0` toward +x. All coefficient functions are evaluated in `w = phi^2`, with series for
//! `phi < 0.2` (branch on the real part), so they are smooth at the straight configuration.

use num_dual::Dual;

use crate::scalar::Scalar;
use crate::spatial::{M3, Pose, V3, V6};

/// The arithmetic the CC pose and subspace formulas need ([`pose_from`], [`subspace_from`]):
/// every [`Scalar`] has it, and so does the second-order jet of the analytic derivatives
/// (`crate::jet`, used by `crate::derivatives`), so both evaluate the one copy of the formulas.
pub(crate) trait CcArith:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Neg<Output = Self>
{
    /// The constant 1.
    fn unit() -> Self;
}

impl<T: Scalar> CcArith for T {
    #[inline]
    fn unit() -> T {
        T::cst(1.0)
    }
}

/// Below this `w = phi^2` the coefficient functions use their series (`phi < 0.2`).
pub const SERIES_SWITCH_W: f64 = 0.04;

/// The five even coefficient functions of the CC transform (model-spec §1.2), as functions of `w`.
#[derive(Clone, Copy, Debug)]
pub struct CcCoefficients<T> {
    /// `sin(phi)/phi`.
    pub s: T,
    /// `(1 - cos phi)/phi^2`.
    pub a: T,
    /// `(phi - sin phi)/phi^3`.
    pub b: T,
    /// `(phi sin phi - 2(1 - cos phi))/phi^4 = 2 da/dw`.
    pub c1: T,
    /// `(phi cos phi - sin phi)/phi^3 = 2 ds/dw`.
    pub c2: T,
    /// `cos(phi)`.
    pub cos_phi: T,
}

#[inline]
fn horner<T: Scalar>(w: T, c: &[f64; 5]) -> T {
    let mut r = T::cst(c[4]);
    for k in (0..4).rev() {
        r = r * w + c[k];
    }
    r
}

impl<T: Scalar> CcCoefficients<T> {
    /// Evaluate at `w = u^2 + v^2`.
    #[inline]
    pub fn new(w: T) -> Self {
        if w.real() < SERIES_SWITCH_W {
            let s = horner(
                w,
                &[1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0],
            );
            let a = horner(
                w,
                &[
                    0.5,
                    -1.0 / 24.0,
                    1.0 / 720.0,
                    -1.0 / 40_320.0,
                    1.0 / 3_628_800.0,
                ],
            );
            let b = horner(
                w,
                &[
                    1.0 / 6.0,
                    -1.0 / 120.0,
                    1.0 / 5040.0,
                    -1.0 / 362_880.0,
                    1.0 / 39_916_800.0,
                ],
            );
            let c1 = horner(
                w,
                &[
                    -1.0 / 12.0,
                    1.0 / 180.0,
                    -1.0 / 6720.0,
                    1.0 / 453_600.0,
                    -1.0 / 47_900_160.0,
                ],
            );
            let c2 = horner(
                w,
                &[
                    -1.0 / 3.0,
                    1.0 / 30.0,
                    -1.0 / 840.0,
                    1.0 / 45_360.0,
                    -1.0 / 3_991_680.0,
                ],
            );
            // cos(phi) = 1 - w a
            let cos_phi = T::one() - w * a;
            CcCoefficients {
                s,
                a,
                b,
                c1,
                c2,
                cos_phi,
            }
        } else {
            let phi = w.sqrt();
            let (sn, cs) = phi.sin_cos();
            let s = sn / phi;
            let omc = T::one() - cs;
            let a = omc / w;
            let pw = phi * w;
            let b = (phi - sn) / pw;
            let c1 = (phi * sn - omc * 2.0) / (w * w);
            let c2 = (phi * cs - sn) / pw;
            CcCoefficients {
                s,
                a,
                b,
                c1,
                c2,
                cos_phi: cs,
            }
        }
    }
}

/// Pose of the top plate in the bottom plate for a CC arc of length `h` \[m\] and angles `(u, v)`
/// \[rad\]: `R = I + s K + a K^2`, `p = h (a v, -a u, s)`.
#[inline]
pub fn cc_pose<T: Scalar>(u: T, v: T, h: T) -> Pose<T> {
    let k = CcCoefficients::new(u * u + v * v);
    pose_from(&k, u, v, h)
}

#[inline]
pub(crate) fn pose_from<T: CcArith>(k: &CcCoefficients<T>, u: T, v: T, h: T) -> Pose<T> {
    let av = k.a * v;
    let au = k.a * u;
    let r: M3<T> = [
        [T::unit() - av * v, au * v, k.s * v],
        [au * v, T::unit() - au * u, -(k.s * u)],
        [-(k.s * v), k.s * u, k.cos_phi],
    ];
    let p: V3<T> = [h * av, -(h * au), h * k.s];
    Pose { r, p }
}

/// Centre of mass of a uniform CC segment in its bottom-plate frame: `h (b v, -b u, a)`.
pub fn cc_com<T: Scalar>(u: T, v: T, h: T) -> V3<T> {
    let k = CcCoefficients::new(u * u + v * v);
    [h * k.b * v, -(h * k.b * u), h * k.a]
}

/// Motion subspace `S(q)` (6x2, distal coordinates, `[angular; linear]`) of a CC arc, as two
/// columns: `S = [R^T J_w; R^T J_v]` (model-spec §1.4).
#[inline]
pub fn cc_motion_subspace<T: Scalar>(u: T, v: T, h: T) -> [V6<T>; 2] {
    let k = CcCoefficients::new(u * u + v * v);
    let pose = pose_from(&k, u, v, h);
    subspace_from(&k, &pose, u, v, h)
}

/// `R^T x`.
#[inline]
fn rotate_back<T: CcArith>(r: &M3<T>, x: &V3<T>) -> V3<T> {
    [
        r[0][0] * x[0] + r[1][0] * x[1] + r[2][0] * x[2],
        r[0][1] * x[0] + r[1][1] * x[1] + r[2][1] * x[2],
        r[0][2] * x[0] + r[1][2] * x[1] + r[2][2] * x[2],
    ]
}

#[inline]
pub(crate) fn subspace_from<T: CcArith>(
    k: &CcCoefficients<T>,
    pose: &Pose<T>,
    u: T,
    v: T,
    h: T,
) -> [V6<T>; 2] {
    // R^T J_w (closed form, spec §1.4).
    let buv = k.b * u * v;
    let w0 = [T::unit() - k.b * v * v, buv, k.a * v];
    let w1 = [buv, T::unit() - k.b * u * u, -(k.a * u)];
    // J_v in the proximal frame, then rotated into the distal frame.
    let c1uv = k.c1 * u * v;
    let jv0 = [h * c1uv, -(h * (k.a + k.c1 * u * u)), h * k.c2 * u];
    let jv1 = [h * (k.a + k.c1 * v * v), -(h * c1uv), h * k.c2 * v];
    let l0 = rotate_back(&pose.r, &jv0);
    let l1 = rotate_back(&pose.r, &jv1);
    [
        [w0[0], w0[1], w0[2], l0[0], l0[1], l0[2]],
        [w1[0], w1[1], w1[2], l1[0], l1[1], l1[2]],
    ]
}

/// Everything RNEA needs from one CC (sub-)joint: its pose, motion subspace and, for a joint rate
/// `(ud, vd)`, the velocity-product acceleration `c_J = Sdot qd` (component-wise derivative in
/// distal coordinates, obtained exactly by evaluating `S` at the dual number `q + eps qd`).
#[derive(Clone, Copy, Debug)]
pub struct CcJointState<T> {
    /// Pose of the distal frame in the proximal frame.
    pub pose: Pose<T>,
    /// Motion subspace columns (distal coordinates).
    pub s: [V6<T>; 2],
    /// `Sdot qd` (distal coordinates); zero when `qd = 0`.
    pub c_j: V6<T>,
}

/// Evaluate a CC joint of length `h` at `(u, v)` with rates `(ud, vd)`.
#[inline]
pub fn cc_joint_state<T: Scalar>(
    u: T,
    v: T,
    ud: T,
    vd: T,
    h: T,
    with_rates: bool,
) -> CcJointState<T> {
    let k = CcCoefficients::new(u * u + v * v);
    let pose = pose_from(&k, u, v, h);
    let s = subspace_from(&k, &pose, u, v, h);
    let mut c_j = [T::zero(); 6];
    if with_rates {
        let ud_ = Dual::new(u, ud);
        let vd_ = Dual::new(v, vd);
        let hd = Dual::from_re(h);
        let kd = CcCoefficients::new(ud_ * ud_ + vd_ * vd_);
        let posed = pose_from(&kd, ud_, vd_, hd);
        let sd = subspace_from(&kd, &posed, ud_, vd_, hd);
        for (i, c) in c_j.iter_mut().enumerate() {
            *c = sd[0][i].eps * ud + sd[1][i].eps * vd;
        }
    }
    CcJointState { pose, s, c_j }
}

/// The inverse map of model-spec §1.6: the `(u, v)` of a CC rotation `R` (valid for `phi < pi`).
pub fn cc_angles_from_rotation(r: &[[f64; 3]; 3]) -> (f64, f64) {
    let phi = (r[0][2] * r[0][2] + r[1][2] * r[1][2])
        .sqrt()
        .atan2(r[2][2]);
    let k = CcCoefficients::<f64>::new(phi * phi);
    (r[2][1] / k.s, r[0][2] / k.s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{axis_angle, cross, mm, mtv};

    fn closed(w: f64) -> [f64; 5] {
        let phi = w.sqrt();
        let (s, c) = phi.sin_cos();
        [
            s / phi,
            (1.0 - c) / w,
            (phi - s) / (phi * w),
            (phi * s - 2.0 * (1.0 - c)) / (w * w),
            (phi * c - s) / (phi * w),
        ]
    }

    #[test]
    fn series_matches_closed_form_at_switch() {
        let w = SERIES_SWITCH_W * (1.0 - 1e-12);
        let k = CcCoefficients::<f64>::new(w);
        let c = closed(w);
        for (x, y) in [k.s, k.a, k.b, k.c1, k.c2].iter().zip(c.iter()) {
            assert!((x - y).abs() < 1e-13, "{x} vs {y}");
        }
        assert!((k.cos_phi - w.sqrt().cos()).abs() < 1e-15);
    }

    #[test]
    fn limits_at_zero() {
        let k = CcCoefficients::<f64>::new(0.0);
        assert_eq!(
            [k.s, k.a, k.b, k.c1, k.c2],
            [1.0, 0.5, 1.0 / 6.0, -1.0 / 12.0, -1.0 / 3.0]
        );
        let k = CcCoefficients::<f64>::new(1e-10);
        assert!((k.c1 + 1.0 / 12.0).abs() < 1e-11);
    }

    #[test]
    fn rotation_is_matrix_exponential() {
        for &(u, v) in &[
            (0.3f64, -0.7f64),
            (1.2, 0.4),
            (1e-5, 2e-5),
            (0.0, 0.0),
            (-1.4, 0.9),
        ] {
            let p = cc_pose(u, v, 0.2);
            let phi: f64 = (u * u + v * v).sqrt();
            let expected = if phi > 0.0 {
                axis_angle(&[u / phi, v / phi, 0.0], phi)
            } else {
                axis_angle(&[1.0, 0.0, 0.0], 0.0)
            };
            for i in 0..3 {
                for j in 0..3 {
                    assert!((p.r[i][j] - expected[i][j]).abs() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn position_is_integrated_arc_and_com_is_arc_average() {
        let (u, v, h) = (0.9, -0.6, 0.2);
        let n = 4000;
        let mut tip = [0.0; 3];
        let mut com = [0.0; 3];
        for i in 0..n {
            let sig = (i as f64 + 0.5) / n as f64;
            let pose = cc_pose(sig * u, sig * v, sig * h);
            // Tangent = third column of R.
            for k in 0..3 {
                tip[k] += pose.r[k][2] * h / n as f64;
                com[k] += pose.p[k] / n as f64;
            }
        }
        let p = cc_pose(u, v, h).p;
        let c = cc_com(u, v, h);
        for k in 0..3 {
            assert!((p[k] - tip[k]).abs() < 1e-8, "tip {k}");
            assert!((c[k] - com[k]).abs() < 1e-8, "com {k}");
        }
    }

    /// Columns of S against central finite differences of the pose: the body twist of the distal
    /// frame for a unit rate in each coordinate.
    #[test]
    fn motion_subspace_against_finite_differences() {
        for &(u, v) in &[
            (0.4f64, -0.8f64),
            (1e-9, 0.0),
            (1e-4, -2e-4),
            (0.0, 0.0),
            (0.15, 0.1),
        ] {
            let h: f64 = 0.2;
            let s = cc_motion_subspace::<f64>(u, v, h);
            let pose = cc_pose(u, v, h);
            let eps = 1e-6;
            for (col, (du, dv)) in [(1.0, 0.0), (0.0, 1.0)].iter().enumerate() {
                let pp = cc_pose(u + du * eps, v + dv * eps, h);
                let pm = cc_pose(u - du * eps, v - dv * eps, h);
                let mut rd = [[0.0; 3]; 3];
                let mut pd = [0.0; 3];
                for i in 0..3 {
                    pd[i] = (pp.p[i] - pm.p[i]) / (2.0 * eps);
                    for j in 0..3 {
                        rd[i][j] = (pp.r[i][j] - pm.r[i][j]) / (2.0 * eps);
                    }
                }
                // [w_body]x = R^T Rdot
                let wb = mm(&crate::spatial::transpose(&pose.r), &rd);
                let w = [wb[2][1], wb[0][2], wb[1][0]];
                let l = mtv(&pose.r, &pd);
                let expected = [w[0], w[1], w[2], l[0], l[1], l[2]];
                for i in 0..6 {
                    assert!(
                        (s[col][i] - expected[i]).abs() < 1e-8,
                        "q=({u},{v}) col {col} row {i}: {} vs {}",
                        s[col][i],
                        expected[i]
                    );
                }
            }
        }
        let s0 = cc_motion_subspace(0.0, 0.0, 0.2);
        assert_eq!(s0[0], [1.0, 0.0, 0.0, 0.0, -0.1, 0.0]);
        assert_eq!(s0[1], [0.0, 1.0, 0.0, 0.1, 0.0, 0.0]);
    }

    #[test]
    fn velocity_product_against_finite_differences() {
        let h: f64 = 0.2;
        for &(u, v, ud, vd) in &[
            (0.4, -0.8, 1.3, -0.7),
            (1e-9, 0.0, 0.5, 2.0),
            (0.0, 0.0, 1.0, 1.0),
        ] {
            let st = cc_joint_state::<f64>(u, v, ud, vd, h, true);
            let eps = 1e-6;
            let sp = cc_motion_subspace(u + ud * eps, v + vd * eps, h);
            let sm = cc_motion_subspace(u - ud * eps, v - vd * eps, h);
            for i in 0..6 {
                let fd = ((sp[0][i] - sm[0][i]) * ud + (sp[1][i] - sm[1][i]) * vd) / (2.0 * eps);
                assert!(
                    (st.c_j[i] - fd).abs() < 1e-7,
                    "row {i}: {} vs {fd}",
                    st.c_j[i]
                );
            }
        }
        let _ = cross::<f64>;
    }

    #[test]
    fn inverse_map_roundtrip() {
        for &(u, v) in &[(0.4, -0.8), (1e-3, 2e-3), (-1.2, 0.3)] {
            let p = cc_pose(u, v, 0.2);
            let (u2, v2) = cc_angles_from_rotation(&p.r);
            assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12);
        }
    }
}
