//! Painting the pieces with `plotters`: a perspective projection by the scene's [`Camera`],
//! the ground grid first, then every piece from the farthest to the nearest (the painter's
//! algorithm; back faces of closed tubes culled), Lambert shading from a light above the eye,
//! and the text and colour bar of the page.

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::StillSettings;
use super::mesh::{self, Piece};
use crate::camera::Camera;
use crate::colormap::colour;
use crate::scene::Scene;

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: std::sync::Once = std::sync::Once::new();

/// Register the shipped font for text (once per process).
pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; a failure would be a build defect (text would be missing).
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const BACKGROUND: RGBColor = RGBColor(246, 246, 243);

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Res = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Everything of sample `k` onto `root` (`ss` pixels per output pixel).
pub(crate) fn draw(root: &Area<'_>, scene: &Scene, k: usize, s: &StillSettings, ss: u32) -> Res {
    root.fill(&BACKGROUND).map_err(err)?;
    let cam = &s.camera;
    let (w, h) = (s.width * ss, s.height * ss);
    let px = |p: [f64; 3]| {
        cam.project(p, w, h)
            .map(|q| (q[0].round() as i32, q[1].round() as i32))
    };
    let f = f64::from(ss);
    ground(root, scene, cam, &px, f)?;
    let mut pieces = Vec::new();
    for (i, tr) in scene.tracks.iter().enumerate() {
        if tr.role == crate::scene::Role::Ghost || i == s.arm {
            mesh::arm(scene, i, k, &mut pieces);
        }
    }
    mesh::paths(scene, s.arm, &mut pieces);
    let axis = 2.0 * scene.grid.spacing_m;
    for (i, c) in [[214u8, 39, 40], [44, 160, 44], [31, 119, 180]]
        .into_iter()
        .enumerate()
    {
        let mut b = [0.0; 3];
        b[i] = axis;
        pieces.push(Piece::Segment {
            a: [0.0; 3],
            b,
            colour: c,
            width_px: 2.0,
            alpha: 1.0,
        });
    }
    let eye = cam.eye();
    let [right, up, fwd] = cam.basis();
    let light = {
        let l: [f64; 3] = std::array::from_fn(|i| -fwd[i] + 0.7 * up[i] - 0.3 * right[i]);
        let n = dot(l, l).sqrt();
        l.map(|x| x / n)
    };
    let depth = |p: &Piece| match p {
        Piece::Face { pts, .. } => {
            pts.iter().map(|q| cam.depth(*q)).sum::<f64>() / pts.len() as f64
        }
        Piece::Segment { a, b, .. } => cam.depth(std::array::from_fn(|i| 0.5 * (a[i] + b[i]))),
        Piece::Dot { p, .. } => cam.depth(*p) - 0.01,
    };
    let mut order: Vec<(f64, usize)> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| (depth(p), i))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (d, i) in order {
        if d <= 0.0 {
            continue;
        }
        match &pieces[i] {
            Piece::Face {
                pts,
                normal,
                fill,
                alpha,
                two_sided,
            } => {
                let c: [f64; 3] = std::array::from_fn(|j| {
                    pts.iter().map(|p| p[j]).sum::<f64>() / pts.len() as f64
                });
                let to_eye: [f64; 3] = std::array::from_fn(|j| eye[j] - c[j]);
                let facing = dot(*normal, to_eye);
                if !two_sided && facing < 0.0 {
                    continue;
                }
                let lambert = dot(*normal, light);
                let lit = 0.42
                    + 0.58
                        * if *two_sided {
                            lambert.abs()
                        } else {
                            lambert.max(0.0)
                        };
                let rgb = fill.map(|x| (f64::from(x) * lit).round().clamp(0.0, 255.0) as u8);
                let poly: Option<Vec<(i32, i32)>> = pts.iter().map(|p| px(*p)).collect();
                if let Some(poly) = poly {
                    let style = RGBColor(rgb[0], rgb[1], rgb[2]).mix(*alpha).filled();
                    root.draw(&Polygon::new(poly, style)).map_err(err)?;
                }
            }
            Piece::Segment {
                a,
                b,
                colour,
                width_px,
                alpha,
            } => {
                if let (Some(a), Some(b)) = (px(*a), px(*b)) {
                    let style = RGBColor(colour[0], colour[1], colour[2])
                        .mix(*alpha)
                        .stroke_width((width_px * f).round().max(1.0) as u32);
                    root.draw(&PathElement::new(vec![a, b], style))
                        .map_err(err)?;
                }
            }
            Piece::Dot {
                p,
                radius_px,
                colour,
            } => {
                if let Some(c) = px(*p) {
                    let style = RGBColor(colour[0], colour[1], colour[2]).filled();
                    root.draw(&Circle::new(c, (radius_px * f).round() as i32, style))
                        .map_err(err)?;
                }
            }
        }
    }
    overlay(root, scene, k, s, f)
}

/// The ground grid's lines (under everything else).
fn ground(
    root: &Area<'_>,
    scene: &Scene,
    cam: &Camera,
    px: &dyn Fn([f64; 3]) -> Option<(i32, i32)>,
    f: f64,
) -> Res {
    let g = &scene.grid;
    let half = f64::from(g.cells) * g.spacing_m / 2.0;
    let (cx, cy) = (g.centre_m[0], g.centre_m[1]);
    for i in 0..=g.cells {
        let o = -half + f64::from(i) * g.spacing_m;
        let major = i % 2 == 0;
        let colour = if major {
            RGBColor(175, 175, 175)
        } else {
            RGBColor(214, 214, 214)
        };
        for (a, b) in [
            ([cx + o, cy - half, g.z_m], [cx + o, cy + half, g.z_m]),
            ([cx - half, cy + o, g.z_m], [cx + half, cy + o, g.z_m]),
        ] {
            // Lines that pass behind the eye are clipped to the part in front of it.
            let (da, db) = (cam.depth(a), cam.depth(b));
            let near = 1e-3 * cam.distance_m;
            if da < near && db < near {
                continue;
            }
            let clip = |p: [f64; 3], q: [f64; 3], dp: f64, dq: f64| {
                if dp >= near {
                    p
                } else {
                    let t = (near - dp) / (dq - dp);
                    std::array::from_fn(|j| p[j] + t * (q[j] - p[j]))
                }
            };
            let (a2, b2) = (clip(a, b, da, db), clip(b, a, db, da));
            if let (Some(p), Some(q)) = (px(a2), px(b2)) {
                root.draw(&PathElement::new(
                    vec![p, q],
                    colour.stroke_width(f.round() as u32),
                ))
                .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// The page's text and colour bar.
fn overlay(root: &Area<'_>, scene: &Scene, k: usize, s: &StillSettings, f: f64) -> Res {
    let tr = &scene.tracks[s.arm];
    let size = (14.0 * f).round() as u32;
    let font = ("sans-serif", size)
        .into_font()
        .color(&RGBColor(34, 34, 34));
    let mut lines = vec![format!("{}: {}", scene.title, tr.label)];
    lines.push(format!(
        "t = {:.2} s of {:.2} s",
        scene.time(k),
        scene.duration_s
    ));
    if let (Some(e), Some(g)) = (&tr.tip_error_m, scene.tracks.first()) {
        let max = e.iter().copied().fold(0.0, f64::max);
        lines.push(format!(
            "tip error to the {}: {:.1} mm (largest {:.1} mm)",
            g.label,
            1e3 * e[k],
            1e3 * max
        ));
    }
    if let (Some(p), Some(r)) = (
        tr.pressures_pa.get(k).filter(|p| !p.is_empty()),
        scene.pressure_range_kpa,
    ) {
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min) / 1e3;
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max) / 1e3;
        lines.push(format!(
            "pressures {lo:.0} to {hi:.0} kPa (limits {:.0} to {:.0} kPa)",
            r[0], r[1]
        ));
    }
    let x0 = (10.0 * f) as i32;
    for (i, l) in lines.iter().enumerate() {
        let y = (10.0 * f + i as f64 * 19.0 * f) as i32;
        root.draw(&Text::new(l.clone(), (x0, y), font.clone()))
            .map_err(err)?;
    }
    if let Some([lo, hi]) = scene.pressure_range_kpa {
        let (bw, bh) = ((18.0 * f) as i32, (200.0 * f) as i32);
        let x = (f64::from(s.width) * f - 90.0 * f) as i32;
        let y = (12.0 * f) as i32;
        for j in 0..bh {
            let c = colour(hi - (hi - lo) * f64::from(j) / f64::from(bh - 1), lo, hi);
            root.draw(&Rectangle::new(
                [(x, y + j), (x + bw, y + j + 1)],
                RGBColor(c[0], c[1], c[2]).filled(),
            ))
            .map_err(err)?;
        }
        root.draw(&Rectangle::new(
            [(x, y), (x + bw, y + bh)],
            RGBColor(120, 120, 120).stroke_width(f as u32),
        ))
        .map_err(err)?;
        for i in 0..=4 {
            let v = lo + (hi - lo) * f64::from(i) / 4.0;
            let yy = y + bh - (f64::from(bh) * f64::from(i) / 4.0) as i32 - (7.0 * f) as i32;
            let label = if i == 4 {
                format!("{v:.0} kPa")
            } else {
                format!("{v:.0}")
            };
            root.draw(&Text::new(
                label,
                (x + bw + (5.0 * f) as i32, yy),
                font.clone(),
            ))
            .map_err(err)?;
        }
    }
    let note = format!(
        "grid {:.0} cm; axes x y z = red green blue",
        scene.grid.spacing_m * 100.0
    );
    let y = (f64::from(s.height) * f - 24.0 * f) as i32;
    root.draw(&Text::new(note, (x0, y), font)).map_err(err)?;
    Ok(())
}
