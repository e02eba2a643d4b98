//! The self-contained HTML page: the template, the vendored three.js bundle, the viewer and the
//! scene as JSON (binary arrays packed, see [`crate::encode`]), all inline, so the file opens
//! offline in any current browser. Nothing is fetched at view time.

use std::path::Path;

use serde::Serialize;
use serde_json::json;

use crate::colormap::VIRIDIS;
use crate::encode::{Packed, pack_f32, pack_i16};
use crate::error::ViewError;
use crate::scene::{Role, Scene};

/// The page's template (`{{TITLE}}`, `{{STYLE}}`, `{{THREE}}`, `{{SCENE}}`, `{{VIEWER}}`).
const TEMPLATE: &str = include_str!("../assets/page.html");
/// The page's style sheet.
const STYLE: &str = include_str!("../assets/viewer.css");
/// The viewer (plain JavaScript over the bundle's `THREE` global).
const VIEWER: &str = include_str!("../assets/viewer.js");
/// three.js and its OrbitControls, bundled once with esbuild (`vendor/three/VENDORED.md`).
pub const THREE_BUNDLE: &str = include_str!("../vendor/three/three.bundle.min.js");

/// The version of the page's scene format.
pub const SCENE_FORMAT: u32 = 1;

#[derive(Serialize)]
struct PageTrack<'a> {
    label: &'a str,
    role: Role,
    end_s: f64,
    colour: String,
    positions: Packed,
    rotations: Packed,
    pressures_kpa: Option<Packed>,
    tip_error_mm: Option<Packed>,
}

/// The scene as the page reads it.
pub fn scene_json(scene: &Scene) -> Result<String, ViewError> {
    let extent = scene
        .bounds
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let scale = (extent / 32000.0).max(1e-6);
    let tracks: Vec<PageTrack<'_>> = scene
        .tracks
        .iter()
        .map(|t| {
            let has_p = t.pressures_pa.iter().any(|r| !r.is_empty());
            PageTrack {
                label: &t.label,
                role: t.role,
                end_s: t.end_s,
                colour: format!("#{:02x}{:02x}{:02x}", t.colour[0], t.colour[1], t.colour[2]),
                positions: pack_i16(t.poses.iter().flat_map(|p| p.p), scale),
                rotations: pack_i16(t.poses.iter().flat_map(|p| p.quaternion()), 1.0 / 32767.0),
                pressures_kpa: has_p
                    .then(|| pack_f32(t.pressures_pa.iter().flatten().map(|p| p / 1e3), 1.0)),
                tip_error_mm: t
                    .tip_error_m
                    .as_ref()
                    .map(|e| pack_f32(e.iter().map(|x| x * 1e3), 1.0)),
            }
        })
        .collect();
    let value = json!({
        "format": SCENE_FORMAT,
        "title": scene.title,
        "robot": scene.robot,
        "source": scene.source,
        "rate_hz": scene.rate_hz,
        "samples": scene.samples,
        "duration_s": scene.duration_s,
        "notes": scene.notes,
        "skeleton": scene.skeleton,
        "colormap": VIRIDIS,
        "pressure_range_kpa": scene.pressure_range_kpa,
        "bounds": scene.bounds,
        "grid": scene.grid,
        "camera": scene.camera,
        "targets": scene.targets,
        "tracks": tracks,
    });
    serde_json::to_string(&value).map_err(|e| ViewError::setting("scene", "json", e.to_string()))
}

/// Text safe inside a `<script>` element: `</` (which could close it) and `<!--` are escaped
/// the JSON way (`<\/`, `<\!--` are not valid JSON, so `\u003c` is used).
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The whole page: each `{{NAME}}` of the template replaced once, scanning the template only
/// (so a title or label that contains braces stays as it is).
pub fn html(scene: &Scene) -> Result<String, ViewError> {
    let json = script_safe(&scene_json(scene)?);
    let title = html_escape(&scene.title);
    let mut out =
        String::with_capacity(TEMPLATE.len() + THREE_BUNDLE.len() + json.len() + VIEWER.len());
    let mut rest = TEMPLATE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let Some(j) = rest[i..].find("}}") else { break };
        out.push_str(match &rest[i + 2..i + j] {
            "TITLE" => &title,
            "STYLE" => STYLE,
            "SCENE" => &json,
            "VIEWER" => VIEWER,
            "THREE" => THREE_BUNDLE,
            other => unreachable!("the page template holds an unknown placeholder {other}"),
        });
        rest = &rest[i + j + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Write the page to `path` atomically (a temporary file beside it, renamed).
pub fn write_html(scene: &Scene, path: &Path) -> Result<(), ViewError> {
    let text = html(scene)?;
    crate::files::write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_inline_part_can_close_its_script() {
        for (name, text) in [("bundle", THREE_BUNDLE), ("viewer", VIEWER)] {
            assert!(!text.to_ascii_lowercase().contains("</script"), "{name}");
            assert!(!text.contains("{{"), "{name} holds a placeholder");
        }
        assert_eq!(script_safe("\"</script>\""), "\"\\u003c/script>\"");
    }
}
