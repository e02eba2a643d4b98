//! Loading a robot model from a description: the one registry of description formats
//! ([`ROBOT_FORMATS`]: file extension -> loader) that the CLI, the Python bindings and the fuzz
//! targets go through. A new format is one entry here; every loader then knows it.

use std::path::Path;

use crate::error::ModelError;
use crate::model::RobotModel;
use crate::soft_arm::SoftArm;
use crate::urdf::UrdfChain;

/// The loader of a format: `(text, source_name, tip)` to a model.
type BuildFn = fn(&str, &str, Option<&str>) -> Result<Box<dyn RobotModel>, ModelError>;

/// A robot description format: the file extension that names it and the loader that turns its
/// text into a model. The entries are [`ROBOT_FORMATS`].
#[derive(Clone, Copy, Debug)]
pub struct RobotFormat {
    /// File extension, lower case and without the dot (`toml`, `urdf`); matched
    /// case-insensitively.
    pub extension: &'static str,
    /// What a description of this format is, for messages (`soft arm`, `rigid chain`).
    pub describes: &'static str,
    /// Whether the caller chooses the tip link (`tip` of [`load_robot`]); a format whose
    /// description fixes its own tip refuses a tip with [`ModelError::TipNotApplicable`].
    pub has_tip_link: bool,
    /// Parse and build: `(text, source_name, tip)`.
    build: BuildFn,
}

/// Every robot description format this build reads.
pub const ROBOT_FORMATS: &[RobotFormat] = &[
    RobotFormat {
        extension: "toml",
        describes: "soft arm",
        has_tip_link: false,
        build: |text, source, _| Ok(Box::new(SoftArm::from_toml_str(text, source)?)),
    },
    RobotFormat {
        extension: "urdf",
        describes: "rigid chain",
        has_tip_link: true,
        build: |text, source, tip| Ok(Box::new(UrdfChain::from_str(text, source, tip)?)),
    },
];

impl RobotFormat {
    /// The format of a file extension or format name (`urdf`, `.URDF`), if any.
    pub fn named(name: &str) -> Option<&'static RobotFormat> {
        let name = name.strip_prefix('.').unwrap_or(name);
        ROBOT_FORMATS
            .iter()
            .find(|f| f.extension.eq_ignore_ascii_case(name))
    }

    /// The format of a file, by its extension; [`ModelError::UnknownFormat`] naming the path and
    /// the extension otherwise.
    pub fn of_path(path: &Path) -> Result<&'static RobotFormat, ModelError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        ext.as_deref()
            .and_then(Self::named)
            .ok_or_else(|| unknown(&path.display().to_string(), ext))
    }

    /// Build a model from the text of a description of this format; `source_name` (a path or
    /// `<string>`) names it in errors, `tip` chooses the tip link where the format has one.
    pub fn from_str(
        &self,
        text: &str,
        source_name: &str,
        tip: Option<&str>,
    ) -> Result<Box<dyn RobotModel>, ModelError> {
        if let Some(t) = tip
            && !self.has_tip_link
        {
            return Err(ModelError::TipNotApplicable {
                source_name: source_name.to_string(),
                tip: t.to_string(),
                format: format!("{} (.{})", self.describes, self.extension),
            });
        }
        (self.build)(text, source_name, tip)
    }

    /// Read a description file of this format and build its model (errors name the path).
    pub fn load(&self, path: &Path, tip: Option<&str>) -> Result<Box<dyn RobotModel>, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        self.from_str(&text, &path.display().to_string(), tip)
    }
}

/// The known formats as a message lists them: `.toml (soft arm) or .urdf (rigid chain)`.
fn known() -> String {
    let all: Vec<String> = ROBOT_FORMATS
        .iter()
        .map(|f| format!(".{} ({})", f.extension, f.describes))
        .collect();
    match all.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

fn unknown(source_name: &str, extension: Option<String>) -> ModelError {
    ModelError::UnknownFormat {
        source_name: source_name.to_string(),
        extension,
        known: known(),
    }
}

/// Load a robot model from a description file, by its extension ([`ROBOT_FORMATS`]): `.toml`
/// gives a [`SoftArm`], `.urdf` a [`UrdfChain`] with the tip link `tip` (default: see
/// [`UrdfChain`]); another extension is [`ModelError::UnknownFormat`], a tip for a format without
/// tip links [`ModelError::TipNotApplicable`], an unreadable file [`ModelError::Io`].
pub fn load_robot(path: &Path, tip: Option<&str>) -> Result<Box<dyn RobotModel>, ModelError> {
    RobotFormat::of_path(path)?.load(path, tip)
}

/// Build a robot model from description text of the format named `format` (an extension:
/// `toml`, `urdf`); `source_name` names the text in errors. An unknown format is
/// [`ModelError::UnknownFormat`].
pub fn load_robot_str(
    text: &str,
    format: &str,
    source_name: &str,
    tip: Option<&str>,
) -> Result<Box<dyn RobotModel>, ModelError> {
    RobotFormat::named(format)
        .ok_or_else(|| unknown(source_name, Some(format.to_string())))?
        .from_str(text, source_name, tip)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_are_found_by_extension_and_unknown_ones_are_named() {
        assert_eq!(RobotFormat::named("URDF").unwrap().extension, "urdf");
        assert_eq!(RobotFormat::named(".toml").unwrap().extension, "toml");
        assert!(RobotFormat::named("sdf").is_none());
        let e = RobotFormat::of_path(Path::new("a/robot.sdf")).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("a/robot.sdf")
                && m.contains("`.sdf`")
                && m.contains(".toml (soft arm) or .urdf (rigid chain)"),
            "{m}"
        );
        let m = RobotFormat::of_path(Path::new("robot"))
            .unwrap_err()
            .to_string();
        assert!(m.contains("no file extension"), "{m}");
        let e = load_robot_str("", "xml", "<string>", None).unwrap_err();
        assert!(matches!(&e, ModelError::UnknownFormat { extension: Some(x), .. } if x == "xml"));
    }

    #[test]
    fn a_tip_is_refused_where_the_description_fixes_it() {
        let text = crate::soft_arm::DEFAULT_ROBOT_TOML;
        let arm = load_robot_str(text, "toml", "<string>", None).unwrap();
        assert_eq!(arm.nq(), 6);
        let e = load_robot_str(text, "toml", "<string>", Some("tool")).unwrap_err();
        assert!(matches!(e, ModelError::TipNotApplicable { .. }), "{e:?}");
        assert!(e.to_string().contains("`tool`"), "{e}");
    }
}
