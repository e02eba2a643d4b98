//! Model-spec §1 (constant-curvature kinematics) and §3.1 (chamber geometry) checks beyond the
//! unit tests in `cc.rs`: random configurations across every `phi` regime, the coefficient
//! identities and their smoothness across the series switch, the arc composition the disk chain
//! relies on, the sign convention, the inverse map, and `K_prs` from fiber arc lengths.

use nalgebra::Matrix3;
use num_dual::{Dual64, HyperDual64};
use proptest::prelude::*;
use softplan_model::cc::{
    CcCoefficients, SERIES_SWITCH_W, cc_angles_from_rotation, cc_com, cc_pose,
};
use softplan_model::{RobotModel, SoftArm};

const H: f64 = 0.2;

fn angles() -> impl Strategy<Value = (f64, f64)> {
    (
        prop_oneof![
            Just(0.0),
            Just(1e-7),
            Just(1e-4),
            Just(1e-2),
            Just(0.2 * (1.0 - 1e-12)),
            Just(0.2 * (1.0 + 1e-12)),
            Just(1.5),
            0.0..3.0f64
        ],
        0.0..std::f64::consts::TAU,
    )
        .prop_map(|(phi, dir)| (phi * dir.cos(), phi * dir.sin()))
}

/// Composite Simpson rule on `[0, 1]` with `n` (even) intervals.
fn simpson(n: usize, f: impl Fn(f64) -> [f64; 3]) -> [f64; 3] {
    let mut acc = [0.0; 3];
    for i in 0..=n {
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let y = f(i as f64 / n as f64);
        for k in 0..3 {
            acc[k] += w * y[k];
        }
    }
    acc.map(|a| a / (3.0 * n as f64))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// `R` is the matrix exponential of `[theta]x` (nalgebra's Padé exponential).
    #[test]
    fn rotation_is_the_matrix_exponential((u, v) in angles()) {
        let k = Matrix3::new(0.0, 0.0, v, 0.0, 0.0, -u, -v, u, 0.0);
        let e = k.exp();
        let r = cc_pose(u, v, H).r;
        for i in 0..3 {
            for j in 0..3 {
                prop_assert!((r[i][j] - e[(i, j)]).abs() < 1e-14, "({u},{v}) R[{i}][{j}]");
            }
        }
    }

    /// `p` is the integral of the tangent along the arc and the centre of mass its average.
    #[test]
    fn position_and_com_are_arc_integrals((u, v) in angles()) {
        let tip = simpson(2000, |s| {
            let r = cc_pose(s * u, s * v, s * H).r;
            [r[0][2] * H, r[1][2] * H, r[2][2] * H]
        });
        let com = simpson(2000, |s| cc_pose(s * u, s * v, s * H).p);
        let p = cc_pose(u, v, H).p;
        let c = cc_com(u, v, H);
        for k in 0..3 {
            prop_assert!((p[k] - tip[k]).abs() < 1e-12, "tip {k}: {} vs {}", p[k], tip[k]);
            prop_assert!((c[k] - com[k]).abs() < 1e-12, "com {k}: {} vs {}", c[k], com[k]);
        }
    }

    /// Arcs of the same curvature compose: `T(a q, a h) T(b q, b h) = T((a + b) q, (a + b) h)`,
    /// which is what lets N + 1 sub-joints represent one CC joint.
    #[test]
    fn arcs_of_equal_curvature_compose((u, v) in angles(), a in 0.0..1.0f64, b in 0.0..1.0f64) {
        let pa = cc_pose(a * u, a * v, a * H);
        let pb = cc_pose(b * u, b * v, b * H);
        let ab = pa.compose(&pb);
        let s = a + b;
        let pc = cc_pose(s * u, s * v, s * H);
        for i in 0..3 {
            prop_assert!((ab.p[i] - pc.p[i]).abs() < 1e-15);
            for j in 0..3 {
                prop_assert!((ab.r[i][j] - pc.r[i][j]).abs() < 1e-14);
            }
        }
    }

    /// The inverse map of §1.6 recovers `(u, v)` for `phi < pi`.
    #[test]
    fn inverse_map((u, v) in angles()) {
        let (u2, v2) = cc_angles_from_rotation(&cc_pose(u, v, H).r);
        prop_assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12, "({u},{v}) -> ({u2},{v2})");
    }
}

/// `c1 = 2 da/dw` and `c2 = 2 ds/dw` in both branches (to 2e-12: the dual derivative of the
/// truncated series of `s` misses its `w^4` term), and the coefficients and their first and second
/// derivatives in `w` are continuous across the series switch.
#[test]
fn coefficient_identities_and_smoothness() {
    for &w in &[
        0.0, 1e-14, 1e-8, 1e-4, 0.01, 0.039, 0.041, 0.3, 1.0, 2.25, 6.0,
    ] {
        let k = CcCoefficients::new(Dual64::new(w, 1.0));
        assert!((k.c1.re - 2.0 * k.a.eps).abs() < 2e-12, "c1 at w = {w}");
        assert!((k.c2.re - 2.0 * k.s.eps).abs() < 2e-12, "c2 at w = {w}");
        assert!((k.cos_phi.re - w.sqrt().cos()).abs() < 1e-15);
    }
    let at = |w: f64| {
        let k = CcCoefficients::new(HyperDual64::new(w, 1.0, 1.0, 0.0));
        [k.s, k.a, k.b, k.c1, k.c2, k.cos_phi]
    };
    let below = at(SERIES_SWITCH_W * (1.0 - 1e-13));
    let above = at(SERIES_SWITCH_W * (1.0 + 1e-13));
    for (i, (x, y)) in below.iter().zip(&above).enumerate() {
        assert!((x.re - y.re).abs() < 5e-14, "function {i}");
        // The closed forms lose digits to cancellation just above the switch, more so in their
        // derivatives (measured jumps: values 2e-14, first derivatives 1.1e-12 for c1, second
        // derivatives 8e-11 for c1): harmless at the 1e-9 level of every Jacobian test.
        assert!((x.eps1 - y.eps1).abs() < 5e-12, "first derivative {i}");
        assert!(
            (x.eps1eps2 - y.eps1eps2).abs() < 5e-10,
            "second derivative {i}"
        );
    }
    // Naive closed forms break down near zero; the series does not (spec §1.3).
    let k = CcCoefficients::<f64>::new(1e-10);
    assert!((k.c1 + 1.0 / 12.0).abs() < 1e-11 && (k.c2 + 1.0 / 3.0).abs() < 1e-10);
}

/// `u > 0` bends the tip toward -y, `v > 0` toward +x (spec §1.1).
#[test]
fn sign_convention() {
    let p = cc_pose(0.3, 0.0, H).p;
    assert!(p[1] < -0.01 && p[0].abs() < 1e-15);
    let p = cc_pose(0.0, 0.3, H).p;
    assert!(p[0] > 0.01 && p[1].abs() < 1e-15);
    // Straight: the tip is h up.
    assert_eq!(cc_pose(0.0, 0.0, H).p, [0.0, 0.0, H]);
}

/// Length of the fiber at angle `psi`, distance `d` from the spine, by integrating its speed along
/// the arc (Simpson, exact tangents from dual numbers).
fn fiber_length(u: f64, v: f64, h: f64, d: f64, psi: f64) -> f64 {
    let delta = [d * psi.cos(), d * psi.sin(), 0.0];
    simpson(2000, |s| {
        let sd = Dual64::new(s, 1.0);
        let pose = cc_pose(sd * u, sd * v, sd * h);
        let x = pose.transform_point(&delta.map(Dual64::from_re));
        let speed = (x[0].eps.powi(2) + x[1].eps.powi(2) + x[2].eps.powi(2)).sqrt();
        [speed, 0.0, 0.0]
    })[0]
}

/// Spec §3.1: a chamber's length is `h + d (u sin psi - v cos psi)`, linear in `q`, so virtual
/// work gives the torque per pascal `count A d (sin psi, -cos psi)`: every column of the default
/// arm's `K_prs` equals `count A dL/dq` from the integrated fiber lengths.
#[test]
fn k_prs_from_fiber_arc_lengths() {
    for &(u, v) in &[(0.0, 0.0), (0.4, -0.7), (-1.1, 0.3), (1e-5, 2e-5)] {
        for &psi in &[0.0, 0.7, std::f64::consts::FRAC_PI_2, 3.0, 4.712] {
            let l = fiber_length(u, v, H, 0.05, psi);
            let expected = H + 0.05 * (u * psi.sin() - v * psi.cos());
            assert!(
                (l - expected).abs() < 1e-11,
                "({u},{v}) psi {psi}: {l} vs {expected}"
            );
        }
    }
    let arm = SoftArm::default_robot();
    let act = arm.actuation().unwrap();
    let k = act.pressure_to_torque();
    let lengths: Vec<f64> = arm
        .description()
        .segments
        .iter()
        .filter_map(|s| match s {
            softplan_model::Segment::SoftJoint(j) => Some(j.length),
            _ => None,
        })
        .collect();
    let (u0, v0) = (0.3, -0.2);
    let eps = 1e-5;
    for (col, c) in act.chambers().iter().enumerate() {
        let h = lengths[c.coord / 2];
        let dl_du = (fiber_length(u0 + eps, v0, h, c.moment_arm, c.angle)
            - fiber_length(u0 - eps, v0, h, c.moment_arm, c.angle))
            / (2.0 * eps);
        let dl_dv = (fiber_length(u0, v0 + eps, h, c.moment_arm, c.angle)
            - fiber_length(u0, v0 - eps, h, c.moment_arm, c.angle))
            / (2.0 * eps);
        let a = f64::from(c.count) * c.area;
        for row in 0..arm.nq() {
            let expected = if row == c.coord {
                a * dl_du
            } else if row == c.coord + 1 {
                a * dl_dv
            } else {
                0.0
            };
            assert!(
                (k[(row, col)] - expected).abs() < 1e-9 * a,
                "K_prs[{row},{col}] = {} vs {expected}",
                k[(row, col)]
            );
        }
    }
}
