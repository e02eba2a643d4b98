//! Issue 15 (A, B): a fixed-size array with the wrong number of elements is refused (serde's
//! `[f64; N]` read the first N of a longer TOML array and dropped the rest), and every TOML error
//! names its full key path; huge numbers print in scientific notation.

use softplan_model::RobotDescription;
use softplan_model::{DEFAULT_ROBOT_TOML, SoftArm};

fn with(from: &str, to: &str) -> String {
    assert!(
        DEFAULT_ROBOT_TOML.contains(from),
        "fixture text `{from}` not found"
    );
    DEFAULT_ROBOT_TOML.replacen(from, to, 1)
}

fn parse_err(text: &str) -> String {
    match RobotDescription::from_toml_str(text, "arm.toml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_fixed_size_array_of_a_robot_file_is_length_checked() {
    let cases = [
        (
            "gravity = [0.0, 0.0, -9.81]",
            "gravity = [0.0, 0.0, -9.81, 5.0]",
            "gravity",
            4,
            3,
        ),
        (
            "stiffness = [136.0, 136.0]",
            "stiffness = [136.0, 136.0, 1.0]",
            "segment[0].stiffness",
            3,
            2,
        ),
        (
            "stiffness = [136.0, 136.0]",
            "stiffness = [136.0]",
            "segment[0].stiffness",
            1,
            2,
        ),
        (
            "com = [0.0, 0.0, 0.115]",
            "com = [0.0, 0.0, 0.115, 0.0]",
            "segment[1].com",
            4,
            3,
        ),
        (
            "inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0]",
            "inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0, 9.0]",
            "segment[1].inertia",
            7,
            6,
        ),
        (
            "axis = [0.7071067811865476, 0.7071067811865476, 0.0]",
            "axis = [0.7071067811865476, 0.7071067811865476, 0.0, 1.0]",
            "segment[1].placement.axis",
            4,
            3,
        ),
        (
            "translation = [0.0, 0.0, 0.0105]",
            "translation = [0.0, 0.0, 0.0105, 0.0]",
            "tool.translation",
            4,
            3,
        ),
    ];
    for (from, to, key, found, expected) in cases {
        let m = parse_err(&with(from, to));
        assert!(m.contains("arm.toml"), "no file in {m}");
        assert!(m.contains(&format!("in `{key}`")), "no key `{key}` in {m}");
        assert!(m.contains(&format!("invalid length {found}")), "{m}");
        assert!(m.contains(&format!("exactly {expected} elements")), "{m}");
    }
    // `rpy` (the other rotation form) too.
    let m = parse_err(&with(
        "axis = [0.7071067811865476, 0.7071067811865476, 0.0]\nangle",
        "rpy = [0.0, 0.0, 0.0, 0.0]\nangle",
    ));
    assert!(
        m.contains("segment[1].placement.rpy") && m.contains("invalid length 4"),
        "{m}"
    );
}

#[test]
fn a_type_error_inside_a_segment_names_the_key_not_the_header() {
    let m = parse_err(&with("disks = 5", "disks = 100000000000"));
    assert!(m.contains("in `segment[0].disks`"), "{m}");
    let m = parse_err(&with("disks = 5", "disks = \"five\""));
    assert!(
        m.contains("in `segment[0].disks`") && m.contains("invalid type"),
        "{m}"
    );
    let m = parse_err(&with(
        "com = [0.0, 0.0, 0.115]",
        "com = [0.0, 0.0, 0.115]\nradius = 1.0",
    ));
    assert!(
        m.contains("`segment[1]`") && m.contains("unknown field `radius`"),
        "{m}"
    );
    assert!(!m.contains("segment[0]"), "{m}");
    let m = parse_err(&with("radius = 0.125\n", ""));
    assert!(
        m.contains("missing field `radius`") && m.contains("segment[0]"),
        "{m}"
    );
}

#[test]
fn huge_values_print_in_scientific_notation() {
    let text = with("p_max = 310000.0", "p_max = 1e300");
    let Err(e) = SoftArm::from_toml_str(&text, "arm.toml") else {
        panic!("accepted p_max = 1e300");
    };
    let m = e.to_string();
    assert!(m.contains("1e300") && m.len() < 300, "{m}");
}

#[test]
fn the_shipped_robots_still_round_trip() {
    let d = RobotDescription::from_toml_str(DEFAULT_ROBOT_TOML, "arm.toml").unwrap();
    let back = RobotDescription::from_toml_str(&d.to_toml_string().unwrap(), "back").unwrap();
    assert_eq!(d, back);
    for f in ["four_joint_arm.toml", "tri_chamber_arm.toml"] {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots")
            .join(f);
        RobotDescription::from_path(&p).unwrap();
    }
}

/// Item E (found by probing): a robot with `mass = 1e300` (model info printed 300 digits),
/// `gravity` of 1e300, `tau_p = 1e-300` or a moment arm of 1e300 loaded and overflowed the
/// dynamics; every number is now bounded by `MAX_MAGNITUDE` and every positive one below by
/// `MIN_POSITIVE`.
#[test]
fn absurd_magnitudes_are_refused_with_the_limit() {
    for (from, to, key, limit) in [
        ("mass = 2.653", "mass = 1e300", "segment[0].mass", "1e9"),
        (
            "gravity = [0.0, 0.0, -9.81]",
            "gravity = [0.0, 0.0, -1e300]",
            "gravity[2]",
            "1e9",
        ),
        (
            "tau_p = 0.2",
            "tau_p = 1e-300",
            "segment[0].chamber[0].tau_p",
            "1e-9",
        ),
        (
            "moment_arm = 0.1\n",
            "moment_arm = 1e300\n",
            "segment[0].chamber[0].moment_arm",
            "1e9",
        ),
        (
            "stiffness = [136.0, 136.0]",
            "stiffness = [1e300, 136.0]",
            "segment[0].stiffness[0]",
            "1e9",
        ),
    ] {
        let text = with(from, to);
        let e = SoftArm::from_toml_str(&text, "arm.toml")
            .err()
            .unwrap_or_else(|| panic!("{to} accepted"));
        let m = e.to_string();
        assert!(
            m.contains(key) && m.contains(limit) && m.len() < 400,
            "{to}: {m}"
        );
    }
}
