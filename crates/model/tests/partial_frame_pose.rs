//! `algorithms::partial_frame_pose`: a frame's pose with its joint moved part of the way.
//! Checked against independent facts: `s = 1` is the frame's own pose, `s = 0` its parent
//! composed with its placement, and along a constant-curvature arc the point at fraction `s`
//! is on the circle through the sub-joint's two ends, at the arc length `s` times the
//! sub-joint's length from its start (constant curvature: equal chords for equal arcs).

use softplan_model::algorithms::{forward_kinematics, frame_poses, partial_frame_pose};
use softplan_model::{JointKind, RobotModel, SoftArm, UrdfChain};

fn arm() -> SoftArm {
    SoftArm::default_robot()
}

#[test]
fn ends_are_the_frame_and_its_proximal_side() {
    let m = arm();
    let q = [0.3, -0.2, 0.5, 0.4, -0.6, 0.1];
    let mut d = m.create_data();
    forward_kinematics(&m, &mut d, &q).unwrap();
    let poses: Vec<_> = frame_poses(&d).collect();
    for (i, (r, p)) in poses.iter().enumerate() {
        let (r1, p1) = partial_frame_pose(&m, &d, &q, i, 1.0).unwrap();
        assert!(
            (r1 - r).amax() < 1e-13 && (p1 - p).amax() < 1e-13,
            "frame {i}"
        );
        let (r0, p0) = partial_frame_pose(&m, &d, &q, i, 0.0).unwrap();
        let fr = &m.chain().frames()[i];
        if fr.placement.p == [0.0; 3] && i > 0 && !matches!(fr.joint, JointKind::Fixed) {
            // No placement: s = 0 is the parent's pose.
            let (rp, pp) = &poses[i - 1];
            assert!(
                (r0 - rp).amax() < 1e-13 && (p0 - pp).amax() < 1e-13,
                "frame {i}"
            );
        }
    }
}

#[test]
fn arc_points_keep_constant_curvature() {
    let m = arm();
    let q = [0.7, -0.4, 1.1, 0.9, -1.2, 0.3];
    let mut d = m.create_data();
    forward_kinematics(&m, &mut d, &q).unwrap();
    for (i, fr) in m.chain().frames().iter().enumerate() {
        let JointKind::ConstantCurvature {
            coord,
            fraction,
            length,
        } = fr.joint
        else {
            continue;
        };
        let phi = fraction * (q[coord].powi(2) + q[coord + 1].powi(2)).sqrt();
        let arc = fraction * length;
        let radius = arc / phi;
        let (_, a) = partial_frame_pose(&m, &d, &q, i, 0.0).unwrap();
        for s in [0.25, 0.5, 0.8] {
            let (_, p) = partial_frame_pose(&m, &d, &q, i, s).unwrap();
            // chord of an arc of angle s phi on a circle of `radius`
            let chord = 2.0 * radius * (0.5 * s * phi).sin();
            assert!(((p - a).norm() - chord).abs() < 1e-12, "frame {i}, s {s}");
        }
        // The tangent (z axis) turns by s phi.
        let (ra, _) = partial_frame_pose(&m, &d, &q, i, 0.0).unwrap();
        let (rs, _) = partial_frame_pose(&m, &d, &q, i, 0.5).unwrap();
        let cos = ra.column(2).dot(&rs.column(2));
        assert!((cos - (0.5 * phi).cos()).abs() < 1e-12, "frame {i}");
    }
}

#[test]
fn revolute_joints_turn_part_of_the_way() {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/double_pendulum.urdf"
    );
    let m = UrdfChain::from_path(std::path::Path::new(urdf), None).unwrap();
    let q = vec![0.8; m.nq()];
    let mut d = m.create_data();
    forward_kinematics(&m, &mut d, &q).unwrap();
    let poses: Vec<_> = frame_poses(&d).collect();
    for (i, fr) in m.chain().frames().iter().enumerate() {
        if let JointKind::Revolute { axis, .. } = fr.joint {
            let (r1, _) = &poses[i];
            let (rh, ph) = partial_frame_pose(&m, &d, &q, i, 0.5).unwrap();
            assert!(
                (ph - poses[i].1).amax() < 1e-13,
                "a revolute joint does not move its origin"
            );
            // Half-way, the remaining turn about the axis is q/2.
            let rel = rh.transpose() * r1;
            let angle = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
            assert!((angle - 0.4).abs() < 1e-12, "frame {i}: {angle}");
            let ax = nalgebra::Vector3::from(axis);
            assert!((rel * ax - ax).amax() < 1e-12);
        }
    }
}

#[test]
fn bad_arguments_are_errors() {
    let m = arm();
    let q = [0.0; 6];
    let mut d = m.create_data();
    forward_kinematics(&m, &mut d, &q).unwrap();
    let n = m.chain().frames().len();
    assert!(partial_frame_pose(&m, &d, &q, n, 0.5).is_err());
    assert!(partial_frame_pose(&m, &d, &q, 0, 1.5).is_err());
    assert!(partial_frame_pose(&m, &d, &q, 0, f64::NAN).is_err());
    assert!(partial_frame_pose(&m, &d, &q[..4], 0, 0.5).is_err());
}
