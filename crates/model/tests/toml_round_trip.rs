//! TOML round trip: `RobotDescription::to_toml_string` then parsing gives an equal description
//! and a model with bit-identical outputs.

use proptest::prelude::*;
use softplan_model::algorithms::{forward_kinematics, inverse_dynamics, mass_matrix};
use softplan_model::{Bias, RobotDescription, RobotModel, SoftArm};
use softplan_model::{Placement, Segment};

fn outputs(arm: &SoftArm) -> Vec<f64> {
    let mut d = arm.create_data();
    let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.25];
    let qd = [0.5, 1.0, -0.7, 0.2, 0.9, -1.1];
    let qdd = [1.0, -2.0, 0.5, 3.0, -1.5, 0.7];
    let mut out = forward_kinematics(arm, &mut d, &q)
        .unwrap()
        .position
        .as_slice()
        .to_vec();
    out.extend_from_slice(
        inverse_dynamics(arm, &mut d, &q, &qd, &qdd)
            .unwrap()
            .as_slice(),
    );
    out.extend_from_slice(mass_matrix(arm, &mut d, &q).unwrap().as_slice());
    if let Some(act) = arm.actuation() {
        out.extend_from_slice(act.pressure_to_torque().as_slice());
        out.extend_from_slice(act.bias_pressures().as_slice());
    }
    out
}

#[test]
fn default_robot_round_trips() {
    let arm = SoftArm::default_robot();
    let text = arm.description().to_toml_string().unwrap();
    let back = RobotDescription::from_toml_str(&text, "<round trip>").unwrap();
    assert_eq!(&back, arm.description());
    let arm2 = SoftArm::from_description(back, "<round trip>").unwrap();
    assert_eq!(outputs(&arm), outputs(&arm2));
    // And the text is stable: serializing again gives the same text.
    assert_eq!(arm2.description().to_toml_string().unwrap(), text);
}

#[test]
fn path_and_string_loading_agree() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/bellows_arm.toml");
    let from_file = SoftArm::from_path(&path).unwrap();
    assert_eq!(
        from_file.description(),
        SoftArm::default_robot().description()
    );
    assert_eq!(outputs(&from_file), outputs(&SoftArm::default_robot()));
}

/// A description with randomly changed parameters, placements in both rotation forms and both
/// allocation modes.
fn perturbed() -> impl Strategy<Value = RobotDescription> {
    (
        prop::collection::vec(0.5..2.0f64, 12),
        1u32..9,
        prop::array::uniform3(-1.0..1.0f64),
        any::<bool>(),
        0.0..310e3f64,
    )
        .prop_map(|(f, disks, r, fixed_bias, bias)| {
            let mut d = SoftArm::default_robot().description().clone();
            let mut k = 0;
            let mut next = || {
                k += 1;
                f[(k - 1) % f.len()]
            };
            for s in d.segments.iter_mut() {
                match s {
                    Segment::SoftJoint(j) => {
                        j.length *= next();
                        j.mass *= next();
                        j.radius *= next();
                        j.disks = disks;
                        j.stiffness[1] *= next();
                        j.damping[0] *= next();
                        for c in j.chambers.iter_mut() {
                            c.area *= next();
                        }
                    }
                    Segment::RigidLink(l) => {
                        l.mass *= next();
                        l.com[2] *= next();
                        l.placement = Placement {
                            translation: l.placement.translation,
                            axis: None,
                            angle: None,
                            rpy: Some(r),
                        };
                    }
                }
            }
            d.tool = Placement {
                translation: [0.01 * r[0], 0.0, 0.05],
                axis: Some([r[0], r[1], 1.0]),
                angle: Some(r[2]),
                rpy: None,
            };
            if fixed_bias {
                d.allocation = Bias::Fixed { pressure: bias };
            }
            d
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_descriptions_round_trip(d in perturbed()) {
        let arm = SoftArm::from_description(d.clone(), "<random>").unwrap();
        let text = d.to_toml_string().unwrap();
        let back = RobotDescription::from_toml_str(&text, "<random>").unwrap();
        prop_assert_eq!(&back, &d);
        let arm2 = SoftArm::from_toml_str(&text, "<random>").unwrap();
        prop_assert_eq!(outputs(&arm), outputs(&arm2));
    }
}
