//! Bad robot descriptions give typed errors that name the file, the field and the value, and never
//! panic: TOML (soft arms) and URDF (rigid chains), loaded from files through `load_robot`.

mod common;

use std::path::PathBuf;

use softplan_model::DEFAULT_ROBOT_TOML;
use softplan_model::{ModelError, load_robot};

/// Write `text` to a file named `name` in the test's scratch directory.
fn write(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_descriptions");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Load `text` from a file `name` and return the error and its message; the message must name the
/// file and every one of `parts`.
fn load_err(name: &str, text: &str, parts: &[&str]) -> (ModelError, String) {
    let path = write(name, text);
    let err = match load_robot(&path, None) {
        Ok(m) => panic!("{name}: loaded {:?} instead of failing", m.name()),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(
        msg.contains(&path.display().to_string()),
        "{name}: no file in `{msg}`"
    );
    for p in parts {
        assert!(msg.contains(p), "{name}: `{p}` not in `{msg}`");
    }
    (err, msg)
}

/// The default robot with the first occurrence of `from` replaced by `to`.
fn toml_with(from: &str, to: &str) -> String {
    assert!(
        DEFAULT_ROBOT_TOML.contains(from),
        "fixture text `{from}` not found"
    );
    DEFAULT_ROBOT_TOML.replacen(from, to, 1)
}

#[test]
fn the_unmodified_default_robot_loads() {
    let path = write("good.toml", DEFAULT_ROBOT_TOML);
    let m = load_robot(&path, None).unwrap();
    assert_eq!(m.nq(), 6);
    assert!(m.actuation().is_some());
}

#[test]
fn toml_missing_key() {
    let (e, _) = load_err(
        "missing_key.toml",
        &toml_with("radius = 0.125\n", ""),
        &["missing field `radius`"],
    );
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
}

#[test]
fn toml_unknown_key() {
    let (e, _) = load_err(
        "unknown_key.toml",
        &toml_with("radius = 0.125\n", "radius = 0.125\ncolour = \"red\"\n"),
        &["unknown field `colour`"],
    );
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
    // A misspelt top-level key, with its line.
    let (e, msg) = load_err(
        "unknown_top_key.toml",
        &toml_with(
            "name = \"bellows_arm\"",
            "name = \"bellows_arm\"\ngravty = [0.0, 0.0, -9.81]",
        ),
        &["unknown field `gravty`"],
    );
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
    assert!(msg.contains("line 12"), "{msg}");
}

#[test]
fn toml_negative_mass() {
    let (e, _) = load_err(
        "negative_mass.toml",
        &toml_with("mass = 2.653", "mass = -2.653"),
        &["segment[0].mass", "-2.653", "must be positive"],
    );
    assert!(
        matches!(e, ModelError::InvalidParameter { ref field, .. } if field == "segment[0].mass")
    );
    // A rigid link's mass may be zero but not negative.
    load_err(
        "negative_link_mass.toml",
        &toml_with("mass = 3.881", "mass = -3.881"),
        &["segment[1].mass", "-3.881", "negative"],
    );
}

#[test]
fn toml_non_positive_definite_inertia() {
    let (e, _) = load_err(
        "bad_inertia.toml",
        &toml_with(
            "inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0]",
            "inertia = [0.108, 0.108, 0.023, 0.5, 0.0, 0.0]",
        ),
        &["segment[1].inertia", "0.5", "positive semi-definite"],
    );
    assert!(matches!(e, ModelError::InvalidParameter { .. }), "{e:?}");
    load_err(
        "negative_inertia.toml",
        &toml_with(
            "inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0]",
            "inertia = [-0.108, 0.108, 0.023, 0.0, 0.0, 0.0]",
        ),
        &["segment[1].inertia", "-0.108"],
    );
}

/// Regression (found while writing these tests): an indefinite inertia whose leading principal
/// minors are all zero, `[[0, 0, 0], [0, 1, 2], [0, 2, 1]]` (eigenvalues 3, 0, -1), passed the
/// leading-minor test of `check_inertia`.
#[test]
fn toml_indefinite_inertia_with_zero_leading_minors() {
    let (e, _) = load_err(
        "indefinite_zero_minors.toml",
        &toml_with(
            "inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0]",
            "inertia = [0.0, 1.0, 1.0, 0.0, 0.0, 2.0]",
        ),
        &[
            "segment[1].inertia",
            "[0.0, 1.0, 1.0, 0.0, 0.0, 2.0]",
            "positive semi-definite",
        ],
    );
    assert!(matches!(e, ModelError::InvalidParameter { .. }), "{e:?}");
}

#[test]
fn toml_nan() {
    let (e, _) = load_err(
        "nan.toml",
        &toml_with("length = 0.2", "length = nan"),
        &["segment[0].length", "NaN", "finite"],
    );
    assert!(matches!(e, ModelError::InvalidParameter { .. }), "{e:?}");
    load_err(
        "nan_com.toml",
        &toml_with("com = [0.0, 0.0, 0.115]", "com = [0.0, nan, 0.115]"),
        &["segment[1].com[1]", "NaN"],
    );
    load_err(
        "inf_gravity.toml",
        &toml_with("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -inf]"),
        &["gravity[2]", "-inf"],
    );
}

#[test]
fn toml_limits_reversed() {
    let (e, _) = load_err(
        "reversed_limits.toml",
        &toml_with(
            "lower = [-0.8726646259971648, -0.8726646259971648]\nupper = [0.8726646259971648, 0.8726646259971648]",
            "lower = [0.8726646259971648, -0.8726646259971648]\nupper = [-0.8726646259971648, 0.8726646259971648]",
        ),
        &[
            "segment[0].lower[0]",
            "0.8726646259971648",
            "below the upper limit",
        ],
    );
    assert!(matches!(e, ModelError::InvalidParameter { .. }), "{e:?}");
    load_err(
        "reversed_pressure.toml",
        &toml_with(
            "p_min = 0.0\np_max = 310000.0",
            "p_min = 400000.0\np_max = 310000.0",
        ),
        &["segment[0].chamber[0].p_min", "400000", "p_max"],
    );
}

#[test]
fn toml_wrong_format_version() {
    let (e, _) = load_err(
        "version.toml",
        &toml_with("format_version = 1", "format_version = 2"),
        &["format_version", "2"],
    );
    assert!(
        matches!(e, ModelError::InvalidParameter { ref field, .. } if field == "format_version")
    );
}

#[test]
fn toml_syntax_error() {
    let (e, msg) = load_err(
        "syntax.toml",
        &toml_with("mass = 2.653", "mass = = 2.653"),
        &[],
    );
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
    assert!(msg.contains("line"), "{msg}");
}

const URDF_OK: &str = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="a">
    <inertial><origin xyz="0 0 0.1"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="b">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

fn urdf_with(from: &str, to: &str) -> String {
    assert!(URDF_OK.contains(from), "fixture text `{from}` not found");
    URDF_OK.replacen(from, to, 1)
}

#[test]
fn the_unmodified_urdf_loads() {
    let path = write("good.urdf", URDF_OK);
    let m = load_robot(&path, None).unwrap();
    assert_eq!(m.nq(), 2);
    let m = load_robot(&path, Some("a")).unwrap();
    assert_eq!(m.nq(), 1);
}

#[test]
fn urdf_floating_and_planar_joints() {
    let (e, _) = load_err(
        "floating.urdf",
        &urdf_with(
            r#"<joint name="j2" type="revolute">"#,
            r#"<joint name="j2" type="floating">"#,
        ),
        &["joint `j2`", "floating", "not supported"],
    );
    assert!(matches!(e, ModelError::Unsupported { .. }), "{e:?}");
    load_err(
        "planar.urdf",
        &urdf_with(
            r#"<joint name="j1" type="revolute">"#,
            r#"<joint name="j1" type="planar">"#,
        ),
        &["joint `j1`", "planar"],
    );
}

#[test]
fn urdf_missing_tip() {
    let path = write("tip.urdf", URDF_OK);
    let e = load_robot(&path, Some("gripper")).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ModelError::InvalidParameter { ref field, .. } if field == "tip"));
    assert!(
        msg.contains(&path.display().to_string()) && msg.contains("gripper"),
        "{msg}"
    );
    // A tip with no moving joint above it.
    let e = load_robot(&path, Some("base")).unwrap_err();
    assert!(e.to_string().contains("no moving joint"), "{e}");
}

#[test]
fn urdf_bad_inertia() {
    let (e, _) = load_err(
        "indefinite.urdf",
        &urdf_with(
            r#"<mass value="1.0"/>
      <inertia ixx="0.01" ixy="0""#,
            r#"<mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.02""#,
        ),
        &[
            "link[a].inertial.inertia",
            "ixy=0.02",
            "positive semi-definite",
        ],
    );
    assert!(matches!(e, ModelError::InvalidParameter { .. }), "{e:?}");
    load_err(
        "negative_mass.urdf",
        &urdf_with(r#"<mass value="0.5"/>"#, r#"<mass value="-0.5"/>"#),
        &["link[b].inertial.mass", "-0.5", "negative"],
    );
    load_err(
        "nan_inertia.urdf",
        &urdf_with(
            r#"izz="0.01"/></inertial>
  </link>
  <link name="b">"#,
            r#"izz="NaN"/></inertial>
  </link>
  <link name="b">"#,
        ),
        &["link[a].inertial.inertia", "izz=NaN"],
    );
}

#[test]
fn urdf_bad_joints() {
    load_err(
        "nan_origin.urdf",
        &urdf_with(r#"<origin xyz="0 0 0.3"/>"#, r#"<origin xyz="0 nan 0.3"/>"#),
        &["joint[j2].origin.xyz", "NaN"],
    );
    load_err(
        "zero_axis.urdf",
        &urdf_with(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#),
        &["joint[j2].axis.xyz", "0 0 0", "non-zero"],
    );
    load_err(
        "reversed.urdf",
        &urdf_with(
            r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#,
            r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>
  </joint>
</robot>"#,
        ),
        &["joint[j2].limit.lower", "1", "upper limit -1"],
    );
    load_err(
        "unknown_parent.urdf",
        &urdf_with(r#"<parent link="a"/>"#, r#"<parent link="arm"/>"#),
        &["joint[j2].parent", "arm", "no <link>"],
    );
    load_err(
        "two_parents.urdf",
        &urdf_with(
            r#"<parent link="a"/><child link="b"/>"#,
            r#"<parent link="a"/><child link="a"/>"#,
        ),
        &["joint[j2].child", "already the child of joint `j1`"],
    );
}

#[test]
fn urdf_malformed_xml() {
    let (e, _) = load_err(
        "malformed.urdf",
        &URDF_OK.replace("</robot>", "</robo>"),
        &["invalid URDF"],
    );
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
    load_err("empty.urdf", "", &["invalid URDF"]);
}

#[test]
fn path_that_does_not_exist() {
    for name in ["no_such_robot.toml", "no_such_robot.urdf"] {
        let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
        let e = load_robot(&path, None).unwrap_err();
        assert!(matches!(e, ModelError::Io { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains(&path.display().to_string()) && msg.contains("cannot read"),
            "{msg}"
        );
    }
}

#[test]
fn unknown_extension() {
    for (name, given) in [
        ("robot.sdf", "`.sdf`"),
        ("robot", "(no file extension)"),
        ("robot.xml", "`.xml`"),
    ] {
        let path = write(name, URDF_OK);
        let e = load_robot(&path, None).unwrap_err();
        assert!(matches!(e, ModelError::UnknownFormat { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains(&path.display().to_string())
                && msg.contains(given)
                && msg.contains(".toml (soft arm) or .urdf (rigid chain)"),
            "{msg}"
        );
    }
    // Extensions are matched case-insensitively.
    let path = write("UPPER.URDF", URDF_OK);
    assert_eq!(load_robot(&path, None).unwrap().nq(), 2);
}

/// Random byte-level damage to a valid description never panics: it loads or gives an error.
#[test]
fn mangled_descriptions_never_panic() {
    let mut rng = common::rng(99);
    for (ext, text) in [("toml", DEFAULT_ROBOT_TOML), ("urdf", URDF_OK)] {
        for k in 0..150 {
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..3 {
                let at = ((common::symmetric(&mut rng) + 1.0) * 0.5 * bytes.len() as f64) as usize;
                let at = at.min(bytes.len() - 1);
                let choices = b"0-.e[]<>\"= nax/";
                let c = ((common::symmetric(&mut rng) + 1.0) * 0.5 * choices.len() as f64) as usize;
                bytes[at] = choices[c.min(choices.len() - 1)];
            }
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let path = write(&format!("mangled_{k}.{ext}"), &text);
            let _ = load_robot(&path, None);
        }
    }
}
