//! Still images of a scene without a browser: PNG frames and animated GIFs drawn with
//! `plotters` (see [`paint`] for how), at twice the size and averaged down for smooth edges.

mod mesh;
mod paint;

use std::path::Path;

use image::ImageEncoder;
use plotters::prelude::*;

use crate::camera::Camera;
use crate::error::ViewError;
use crate::scene::Scene;

/// Supersampling: pixels drawn per output pixel, along each axis.
const SUPERSAMPLE: u32 = 2;
/// Largest number of frames of a GIF.
pub const MAX_GIF_FRAMES: usize = 1000;

/// What a still image shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StillSettings {
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
    /// The camera (its vertical field of view spans the height).
    pub camera: Camera,
    /// The track drawn solid (an index into [`Scene::tracks`]); the ghost is drawn too.
    pub arm: usize,
}

impl StillSettings {
    fn validate(&self, scene: &Scene) -> Result<(), ViewError> {
        self.camera.validate()?;
        if !(16..=8192).contains(&self.width) || !(16..=8192).contains(&self.height) {
            return Err(ViewError::setting(
                "size",
                format!("{}x{}", self.width, self.height),
                "each side must be in 16..=8192 pixels",
            ));
        }
        if self.arm >= scene.tracks.len() {
            return Err(ViewError::setting(
                "arm",
                self.arm,
                format!("the scene has {} tracks", scene.tracks.len()),
            ));
        }
        Ok(())
    }
}

/// Sample `k` of the scene as RGB pixels (`width * height * 3`, rows top first).
pub fn render(scene: &Scene, k: usize, s: &StillSettings) -> Result<Vec<u8>, ViewError> {
    s.validate(scene)?;
    if k >= scene.samples {
        return Err(ViewError::setting(
            "sample",
            k,
            format!("the scene has {} samples", scene.samples),
        ));
    }
    paint::register_font();
    let (w, h) = (s.width * SUPERSAMPLE, s.height * SUPERSAMPLE);
    let mut big = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut big, (w, h)).into_drawing_area();
        paint::draw(&root, scene, k, s, SUPERSAMPLE).map_err(|message| ViewError::Draw {
            path: "frame".into(),
            message,
        })?;
        root.present().map_err(|e| ViewError::Draw {
            path: "frame".into(),
            message: e.to_string(),
        })?;
    }
    Ok(downsample(&big, w, h, SUPERSAMPLE))
}

/// Average `f x f` blocks.
fn downsample(big: &[u8], w: u32, h: u32, f: u32) -> Vec<u8> {
    let (ow, oh) = (w / f, h / f);
    let mut out = vec![0u8; (ow * oh * 3) as usize];
    for y in 0..oh {
        for x in 0..ow {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..f {
                    for dx in 0..f {
                        sum += u32::from(big[(((y * f + dy) * w + x * f + dx) * 3 + c) as usize]);
                    }
                }
                out[((y * ow + x) * 3 + c) as usize] = ((sum + f * f / 2) / (f * f)) as u8;
            }
        }
    }
    out
}

/// Sample `k` as a PNG file.
pub fn write_png(scene: &Scene, k: usize, s: &StillSettings, path: &Path) -> Result<(), ViewError> {
    let rgb = render(scene, k, s)?;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&rgb, s.width, s.height, image::ColorType::Rgb8)
        .map_err(|e| ViewError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    crate::files::write_atomic(path, &bytes)
}

/// The whole motion as an animated GIF, `fps` frames per second of the motion's time (the
/// last frame held for a second). Returns the number of frames.
pub fn write_gif(
    scene: &Scene,
    s: &StillSettings,
    fps: f64,
    path: &Path,
) -> Result<usize, ViewError> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 60.0) {
        return Err(ViewError::setting("fps", fps, "must be in (0, 60]"));
    }
    let frames = (scene.duration_s * fps).floor() as usize + 1;
    if frames > MAX_GIF_FRAMES {
        return Err(ViewError::setting(
            "fps",
            fps,
            format!(
                "gives {frames} frames over {} s; at most {MAX_GIF_FRAMES}",
                scene.duration_s
            ),
        ));
    }
    let draw_err = |e: &dyn std::fmt::Display| ViewError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    {
        let (w, h) = (
            u16::try_from(s.width).map_err(|e| draw_err(&e))?,
            u16::try_from(s.height).map_err(|e| draw_err(&e))?,
        );
        let mut enc = gif::Encoder::new(&mut bytes, w, h, &[]).map_err(|e| draw_err(&e))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| draw_err(&e))?;
        let delay = (100.0 / fps).round() as u16;
        for i in 0..frames {
            let k = scene.sample_at(i as f64 / fps)?;
            let rgb = render(scene, k, s)?;
            let mut frame = gif::Frame::from_rgb_speed(w, h, &rgb, 10);
            frame.delay = if i + 1 == frames {
                delay.max(100)
            } else {
                delay
            };
            enc.write_frame(&frame).map_err(|e| draw_err(&e))?;
        }
    }
    crate::files::write_atomic(path, &bytes)?;
    Ok(frames)
}
