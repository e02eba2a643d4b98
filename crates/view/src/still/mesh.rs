//! The scene at one time as flat, shaded pieces in the world: quads of the tubes (spines,
//! chambers, links, the tool), the disks as polygons, path segments and dots. The same parts the
//! page draws, from the same slot poses.

use crate::colormap::colour;
use crate::scene::{Role, Scene};
use crate::skeleton::SlotPose;

/// One drawable piece.
#[derive(Clone, Debug)]
pub(crate) enum Piece {
    /// A filled polygon (world points), with its outward normal for shading and culling.
    Face {
        pts: Vec<[f64; 3]>,
        normal: [f64; 3],
        fill: [u8; 3],
        alpha: f64,
        /// Drawn from both sides (disks).
        two_sided: bool,
    },
    /// A line segment.
    Segment {
        a: [f64; 3],
        b: [f64; 3],
        colour: [u8; 3],
        width_px: f64,
        alpha: f64,
    },
    /// A dot of a radius in pixels.
    Dot {
        p: [f64; 3],
        radius_px: f64,
        colour: [u8; 3],
    },
}

pub(crate) const SPINE: [u8; 3] = [74, 74, 74];
const DISK: [u8; 3] = [216, 216, 216];
const PLATE: [u8; 3] = [154, 154, 154];
const LINK: [u8; 3] = [141, 147, 156];
const TOOL: [u8; 3] = [217, 140, 31];
const JOINT: [u8; 3] = [61, 111, 180];
const GHOST: [u8; 3] = [127, 155, 191];
pub(crate) const TARGET: [u8; 3] = [214, 39, 40];

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The slot's x and y axes (the plane of a tube's ring).
fn ring_axes(pose: &SlotPose) -> ([f64; 3], [f64; 3]) {
    (
        [pose.r[0][0], pose.r[1][0], pose.r[2][0]],
        [pose.r[0][1], pose.r[1][1], pose.r[2][1]],
    )
}

/// Quads of a tube through `centres` with rings spanned by `axes`.
fn tube(
    out: &mut Vec<Piece>,
    centres: &[[f64; 3]],
    axes: &[([f64; 3], [f64; 3])],
    radius: f64,
    sides: usize,
    fill: [u8; 3],
    alpha: f64,
) {
    let ring = |c: [f64; 3], (x, y): ([f64; 3], [f64; 3]), s: usize| {
        let th = 2.0 * std::f64::consts::PI * s as f64 / sides as f64;
        let d = add(scale(x, th.cos()), scale(y, th.sin()));
        (add(c, scale(d, radius)), d)
    };
    for a in 0..centres.len().saturating_sub(1) {
        for s in 0..sides {
            let (p00, n00) = ring(centres[a], axes[a], s);
            let (p01, n01) = ring(centres[a], axes[a], s + 1);
            let (p10, n10) = ring(centres[a + 1], axes[a + 1], s);
            let (p11, n11) = ring(centres[a + 1], axes[a + 1], s + 1);
            let n = add(add(n00, n01), add(n10, n11));
            out.push(Piece::Face {
                pts: vec![p00, p01, p11, p10],
                normal: scale(n, 1.0 / norm(n).max(1e-12)),
                fill,
                alpha,
                two_sided: false,
            });
        }
    }
}

/// A straight tube from `a` to `b`.
fn rod(out: &mut Vec<Piece>, a: [f64; 3], b: [f64; 3], radius: f64, fill: [u8; 3], alpha: f64) {
    let d = sub(b, a);
    let len = norm(d);
    if len < 1e-9 {
        return;
    }
    let z = scale(d, 1.0 / len);
    let helper = if z[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let x = cross(helper, z);
    let x = scale(x, 1.0 / norm(x));
    let y = cross(z, x);
    tube(out, &[a, b], &[(x, y), (x, y)], radius, 10, fill, alpha);
}

/// A disk of `radius` in the slot's xy plane, as wedges (small pieces sort well among the
/// chamber tubes that pass through the disk).
fn disk(out: &mut Vec<Piece>, pose: &SlotPose, radius: f64, fill: [u8; 3], alpha: f64) {
    const WEDGES: usize = 24;
    let (x, y) = ring_axes(pose);
    let rim = |s: usize| {
        let th = 2.0 * std::f64::consts::PI * s as f64 / WEDGES as f64;
        add(
            pose.p,
            scale(add(scale(x, th.cos()), scale(y, th.sin())), radius),
        )
    };
    for s in 0..WEDGES {
        out.push(Piece::Face {
            pts: vec![pose.p, rim(s), rim(s + 1)],
            normal: [pose.r[0][2], pose.r[1][2], pose.r[2][2]],
            fill,
            alpha,
            two_sided: true,
        });
    }
}

/// The pieces of one track's arm at sample `k`.
pub(crate) fn arm(scene: &Scene, track: usize, k: usize, out: &mut Vec<Piece>) {
    let sk = &scene.skeleton;
    let tr = &scene.tracks[track];
    let ghost = tr.role == Role::Ghost;
    let poses = scene.poses(track, k);
    let (alpha, tint) = if ghost {
        (0.22, Some(GHOST))
    } else {
        (1.0, None)
    };
    let c = |rgb: [u8; 3]| tint.unwrap_or(rgb);
    for seg in &sk.soft {
        let centres: Vec<[f64; 3]> = seg.slots.iter().map(|&s| poses[s].p).collect();
        let axes: Vec<_> = seg.slots.iter().map(|&s| ring_axes(&poses[s])).collect();
        tube(out, &centres, &axes, seg.spine_radius_m, 8, c(SPINE), alpha);
        let plates = [seg.slots[0], seg.slots[seg.slots.len() - 1]];
        for (i, &slot) in plates.iter().chain(&seg.disks).enumerate() {
            disk(
                out,
                &poses[slot],
                seg.radius_m,
                c(if i < 2 { PLATE } else { DISK }),
                alpha,
            );
        }
    }
    let pressures = tr.pressures_pa.get(k).filter(|p| !p.is_empty());
    for (ci, ch) in sk.chambers.iter().enumerate() {
        let seg = &sk.soft[ch.segment];
        let (ox, oy) = (
            ch.offset_m * ch.angle_rad.cos(),
            ch.offset_m * ch.angle_rad.sin(),
        );
        let centres: Vec<[f64; 3]> = seg
            .slots
            .iter()
            .map(|&s| poses[s].apply([ox, oy, 0.0]))
            .collect();
        let axes: Vec<_> = seg.slots.iter().map(|&s| ring_axes(&poses[s])).collect();
        let fill = match (pressures, scene.pressure_range_kpa) {
            (Some(p), Some([lo, hi])) if !ghost => colour(p[ci] / 1e3, lo, hi),
            _ => c([136, 136, 136]),
        };
        tube(out, &centres, &axes, ch.tube_radius_m, 10, fill, alpha);
    }
    for l in &sk.links {
        rod(
            out,
            poses[l.from].p,
            poses[l.to].p,
            l.radius_m,
            c(LINK),
            alpha,
        );
    }
    for j in &sk.joints {
        let pose = &poses[j.slot];
        let ax = sub(pose.apply(j.axis), pose.p);
        let r = 1.6 * sk.link_radius_m;
        rod(
            out,
            add(pose.p, scale(ax, -r)),
            add(pose.p, scale(ax, r)),
            r,
            c(JOINT),
            alpha,
        );
    }
    let (a, b) = (poses[sk.tool[0]].p, poses[sk.tool[1]].p);
    rod(out, a, b, 0.5 * sk.link_radius_m, c(TOOL), alpha);
    if !ghost {
        out.push(Piece::Dot {
            p: b,
            radius_px: 5.0,
            colour: TOOL,
        });
    }
}

/// The tip paths (the shown arm's and the ghost's in full, the other arms' faint) and the
/// targets.
pub(crate) fn paths(scene: &Scene, shown: usize, out: &mut Vec<Piece>) {
    let tip = scene.skeleton.tip_slot();
    let n = scene.skeleton.slots;
    for (i, tr) in scene.tracks.iter().enumerate() {
        let (width, alpha) = match (tr.role, i == shown) {
            (Role::Ghost, _) => (1.5, 0.9),
            (Role::Arm, true) => (2.0, 1.0),
            (Role::Arm, false) => (1.0, 0.3),
        };
        for k in 1..scene.samples {
            if tr.role == Role::Ghost && k % 4 >= 2 {
                continue; // dashed
            }
            out.push(Piece::Segment {
                a: tr.poses[(k - 1) * n + tip].p,
                b: tr.poses[k * n + tip].p,
                colour: tr.colour,
                width_px: width,
                alpha,
            });
        }
    }
    for t in &scene.targets {
        out.push(Piece::Dot {
            p: *t,
            radius_px: 6.0,
            colour: TARGET,
        });
    }
}
