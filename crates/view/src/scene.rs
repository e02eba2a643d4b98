//! The scene: everything a view shows, as data. The structure of the robot ([`Skeleton`]),
//! and per *track* (the plan, a tracked run, the arm at rest) its slots' world poses and its
//! chamber pressures on one uniform time grid, the tip error of each tracked run against the
//! ghost (the plan or the reference), the targets, the bounds, a ground grid and the default
//! camera. [`SceneBuilder`] makes it from a model and [`Motion`]s; the page and the still
//! images draw it.

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;

use crate::camera::{Camera, CameraSpec};
use crate::error::ViewError;
use crate::motion::Motion;
use crate::skeleton::{Skeleton, SlotPose};

/// Largest number of time samples of a scene (per track): 2000 s at 50 Hz.
pub const MAX_SAMPLES: usize = 100_000;

/// How a scene is sampled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ViewSettings {
    /// Display rate: samples per second of the time grid \[Hz\] (recorded series are
    /// interpolated onto it; plans resampled at it).
    pub rate_hz: f64,
    /// Pieces each arc between two disks is drawn with (the backbone's sampling).
    pub pieces_per_disk: u32,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            rate_hz: 50.0,
            pieces_per_disk: 4,
        }
    }
}

impl ViewSettings {
    /// Check the ranges: `rate_hz` finite in `(0, 1000]`, `pieces_per_disk` in `1..=32`.
    pub fn validate(&self) -> Result<(), ViewError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= 1000.0) {
            return Err(ViewError::setting(
                "rate_hz",
                self.rate_hz,
                "must be finite, > 0 and at most 1000 Hz",
            ));
        }
        if !(1..=32).contains(&self.pieces_per_disk) {
            return Err(ViewError::setting(
                "pieces_per_disk",
                self.pieces_per_disk,
                "must be in 1..=32",
            ));
        }
        Ok(())
    }
}

/// What a track is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// The reference (a plan beside its tracked runs, a simulation's reference): drawn as a
    /// translucent ghost; tip errors are measured against it.
    Ghost,
    /// An arm drawn solid with its chamber pressures (the plan of a plan directory, a tracked
    /// run, the robot at rest).
    Arm,
}

/// One arm's motion on the scene's time grid.
#[derive(Clone, Debug)]
pub struct Track {
    /// Label (`plan`, `nominal`, `mpc_hardware_like`).
    pub label: String,
    /// Ghost or arm.
    pub role: Role,
    /// Time of its own last sample \[s\] (it is held after).
    pub end_s: f64,
    /// Colour of its tip path (sRGB).
    pub colour: [u8; 3],
    /// Slot poses, `samples x slots`, sample-major.
    pub poses: Vec<SlotPose>,
    /// Chamber pressures per sample, gauge \[Pa\] (empty rows when unknown).
    pub pressures_pa: Vec<Vec<f64>>,
    /// Distance of its tip to the ghost's tip at the same time, per sample \[m\] (arms of a
    /// scene with a ghost).
    pub tip_error_m: Option<Vec<f64>>,
}

/// A ground grid in a horizontal plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// Height of the plane \[m\].
    pub z_m: f64,
    /// Centre (x, y) \[m\].
    pub centre_m: [f64; 2],
    /// Side of a square cell \[m\].
    pub spacing_m: f64,
    /// Cells along each side.
    pub cells: u32,
}

/// Everything a view shows.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Title of the page.
    pub title: String,
    /// The robot's name.
    pub robot: String,
    /// What was read (a path and its kind).
    pub source: String,
    /// Rate of the time grid \[Hz\].
    pub rate_hz: f64,
    /// Number of time samples.
    pub samples: usize,
    /// Last time \[s\].
    pub duration_s: f64,
    /// Notes shown on the page (decimation, how errors are measured).
    pub notes: Vec<String>,
    /// The drawn structure.
    pub skeleton: Skeleton,
    /// Tracks: the ghost (if any) first, then the arms.
    pub tracks: Vec<Track>,
    /// Way points and goal \[m\].
    pub targets: Vec<[f64; 3]>,
    /// Range of the colour bar \[kPa\] (the chambers' limits), when the robot has chambers.
    pub pressure_range_kpa: Option<[f64; 2]>,
    /// Box holding every drawn point \[m\].
    pub bounds: [[f64; 3]; 2],
    /// The ground grid.
    pub grid: Grid,
    /// The default camera.
    pub camera: Camera,
}

impl Scene {
    /// Time of sample `k` \[s\]: `k / rate_hz`, the last one at the duration.
    pub fn time(&self, k: usize) -> f64 {
        (k as f64 / self.rate_hz).min(self.duration_s)
    }

    /// The sample shown at time `t` (the nearest on the grid, clamped to the ends); `t` must
    /// be finite.
    pub fn sample_at(&self, t: f64) -> Result<usize, ViewError> {
        if !t.is_finite() {
            return Err(ViewError::setting("t", t, "must be finite"));
        }
        let k = (t.clamp(0.0, self.duration_s) * self.rate_hz).round() as usize;
        Ok(k.min(self.samples - 1))
    }

    /// Slot poses of `track` at sample `k`.
    pub fn poses(&self, track: usize, k: usize) -> &[SlotPose] {
        let n = self.skeleton.slots;
        &self.tracks[track].poses[k * n..(k + 1) * n]
    }

    /// The arm shown first (the first track with [`Role::Arm`]).
    pub fn main_arm(&self) -> usize {
        self.tracks
            .iter()
            .position(|t| t.role == Role::Arm)
            .unwrap_or(0)
    }
}

/// Tip-path colours of the arms, in order (none is the test markers' magenta or cyan, nor the
/// targets' red).
const PALETTE: [[u8; 3]; 7] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [148, 103, 189],
    [140, 86, 75],
    [188, 189, 34],
    [0, 128, 128],
];
/// The ghost's tip path.
const GHOST_COLOUR: [u8; 3] = [60, 60, 60];

/// Builds a [`Scene`] from a model and its motions.
pub struct SceneBuilder<'m> {
    model: &'m dyn RobotModel,
    settings: ViewSettings,
    camera: CameraSpec,
    title: String,
    source: String,
    ghost: Option<(String, Motion)>,
    arms: Vec<(String, Motion)>,
    targets: Vec<[f64; 3]>,
    notes: Vec<String>,
    description: Option<softplan_model::RobotDescription>,
}

impl<'m> SceneBuilder<'m> {
    /// A builder for `model`; `title` heads the page, `source` says what was read.
    pub fn new(
        model: &'m dyn RobotModel,
        settings: ViewSettings,
        title: impl Into<String>,
        source: impl Into<String>,
    ) -> Self {
        SceneBuilder {
            model,
            settings,
            camera: CameraSpec::default(),
            title: title.into(),
            source: source.into(),
            ghost: None,
            arms: Vec::new(),
            targets: Vec::new(),
            notes: Vec::new(),
            description: None,
        }
    }

    /// The description `model` was built from (a robot file), for the soft segments' radii and
    /// the rigid links' names.
    pub fn description(mut self, description: Option<softplan_model::RobotDescription>) -> Self {
        self.description = description;
        self
    }
    /// The default camera's direction (and distance).
    pub fn camera(mut self, spec: CameraSpec) -> Self {
        self.camera = spec;
        self
    }
    /// The ghost: the reference the arms are measured against.
    pub fn ghost(mut self, label: impl Into<String>, motion: Motion) -> Self {
        self.ghost = Some((label.into(), motion));
        self
    }
    /// An arm drawn solid.
    pub fn arm(mut self, label: impl Into<String>, motion: Motion) -> Self {
        self.arms.push((label.into(), motion));
        self
    }
    /// Way points and goal \[m\].
    pub fn targets(mut self, targets: Vec<[f64; 3]>) -> Self {
        self.targets = targets;
        self
    }
    /// A note for the page (an empty one is dropped).
    pub fn note(mut self, note: impl Into<String>) -> Self {
        let note = note.into();
        if !note.is_empty() {
            self.notes.push(note);
        }
        self
    }

    /// Sample every motion on the grid, pose every slot, measure the tip errors, and frame the
    /// scene.
    pub fn build(self) -> Result<Scene, ViewError> {
        self.settings.validate()?;
        let model = self.model;
        let nq = model.nq();
        let nc = model.actuation().map_or(0, |a| a.num_chambers());
        if self.arms.is_empty() {
            return Err(ViewError::setting(
                "arms",
                0,
                "a scene needs at least one arm",
            ));
        }
        let all: Vec<(&String, &Motion, Role)> = self
            .ghost
            .iter()
            .map(|(l, m)| (l, m, Role::Ghost))
            .chain(self.arms.iter().map(|(l, m)| (l, m, Role::Arm)))
            .collect();
        for (label, m, _) in &all {
            m.validate(nq, nc, label)?;
        }
        let duration = all.iter().map(|(_, m, _)| m.end()).fold(0.0, f64::max);
        let rate = self.settings.rate_hz;
        let samples = (duration * rate - 1e-9).ceil().max(0.0) + 1.0;
        if samples > MAX_SAMPLES as f64 {
            return Err(ViewError::setting(
                "rate_hz",
                rate,
                format!(
                    "gives {samples} samples over {duration} s; at most {MAX_SAMPLES} (lower the rate)"
                ),
            ));
        }
        let samples = samples as usize;
        let skeleton = Skeleton::new(
            model,
            self.description.as_ref(),
            self.settings.pieces_per_disk,
        );
        let mut tracks = Vec::new();
        let mut arm_index = 0;
        for (label, motion, role) in &all {
            let colour = match role {
                Role::Ghost => GHOST_COLOUR,
                Role::Arm => {
                    arm_index += 1;
                    PALETTE[(arm_index - 1) % PALETTE.len()]
                }
            };
            let (poses, pressures_pa) =
                sample_track(model, &skeleton, motion, samples, rate, duration)?;
            tracks.push(Track {
                label: (*label).clone(),
                role: *role,
                end_s: motion.end(),
                colour,
                poses,
                pressures_pa,
                tip_error_m: None,
            });
        }
        tip_errors(&skeleton, samples, &mut tracks);
        let bounds = bounds_of(&skeleton, &tracks, &self.targets);
        let grid = grid_of(&bounds);
        let camera = Camera::fit(&self.camera, bounds[0], bounds[1]);
        camera.validate()?;
        let pressure_range_kpa = (!skeleton.chambers.is_empty()).then(|| {
            let c = &skeleton.chambers;
            [
                c.iter()
                    .map(|c| c.range_kpa[0])
                    .fold(f64::INFINITY, f64::min),
                c.iter()
                    .map(|c| c.range_kpa[1])
                    .fold(f64::NEG_INFINITY, f64::max),
            ]
        });
        let mut notes = self.notes;
        if samples > 1 {
            notes.push(format!(
                "Shown at {rate} Hz: every motion is sampled on one grid of {samples} times (recorded series interpolated linearly, plans by the planner's quintic Hermite resampling)."
            ));
        }
        Ok(Scene {
            title: self.title,
            robot: model.name().to_string(),
            source: self.source,
            rate_hz: rate,
            samples,
            duration_s: duration,
            notes,
            skeleton,
            tracks,
            targets: self.targets,
            pressure_range_kpa,
            bounds,
            grid,
            camera,
        })
    }
}

/// A motion's slot poses (`samples x slots`) and pressures on the grid `k / rate` (the last
/// at `duration`).
fn sample_track(
    model: &dyn RobotModel,
    skeleton: &Skeleton,
    motion: &Motion,
    samples: usize,
    rate: f64,
    duration: f64,
) -> Result<(Vec<SlotPose>, Vec<Vec<f64>>), ViewError> {
    let mut data = model.create_data();
    let mut poses = Vec::with_capacity(samples * skeleton.slots);
    let mut pressures = Vec::with_capacity(samples);
    let (mut q, mut p, mut hint, mut buf) = (Vec::new(), Vec::new(), 0, Vec::new());
    for k in 0..samples {
        let t = (k as f64 / rate).min(duration);
        motion.sample(t, &mut hint, &mut q, &mut p);
        skeleton.poses(model, &mut data, &q, &mut buf)?;
        poses.extend_from_slice(&buf);
        pressures.push(p.clone());
    }
    Ok((poses, pressures))
}

/// With a ghost first, every arm's tip distance to the ghost's tip per sample \[m\].
fn tip_errors(skeleton: &Skeleton, samples: usize, tracks: &mut [Track]) {
    let Some((ghost, arms)) = tracks.split_first_mut() else {
        return;
    };
    if ghost.role != Role::Ghost {
        return;
    }
    let (tip, n) = (skeleton.tip_slot(), skeleton.slots);
    for tr in arms {
        tr.tip_error_m = Some(
            (0..samples)
                .map(|k| {
                    let a = tr.poses[k * n + tip].p;
                    let b = ghost.poses[k * n + tip].p;
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                })
                .collect(),
        );
    }
}

/// The box of every slot of every track at every sample, padded by the largest disk radius,
/// and the targets.
fn bounds_of(skeleton: &Skeleton, tracks: &[Track], targets: &[[f64; 3]]) -> [[f64; 3]; 2] {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let pad = skeleton
        .soft
        .iter()
        .map(|s| s.radius_m)
        .fold(skeleton.link_radius_m, f64::max);
    let mut add = |p: [f64; 3], pad: f64| {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i] - pad);
            hi[i] = hi[i].max(p[i] + pad);
        }
    };
    for tr in tracks {
        for pose in &tr.poses {
            add(pose.p, pad);
        }
    }
    for t in targets {
        add(*t, 0.02);
    }
    add([0.0; 3], 0.0);
    [lo, hi]
}

/// A grid under the scene (at the world's z = 0, or below the lowest point) covering its
/// horizontal extent with 6 to 30 cells of a round size.
fn grid_of(bounds: &[[f64; 3]; 2]) -> Grid {
    let [lo, hi] = bounds;
    // At least half the height, so an upright arm stands on a grid of its size.
    let span = (hi[0] - lo[0])
        .max(hi[1] - lo[1])
        .max(0.5 * (hi[2] - lo[2]))
        .max(1e-3)
        * 1.3;
    let spacing = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|s| span / s <= 20.0)
        .unwrap_or(10.0);
    let cells = ((span / spacing).ceil() as u32).max(6);
    let cells = cells + cells % 2;
    let snap = |x: f64| (x / spacing).round() * spacing;
    let z = if lo[2] < 0.0 {
        (lo[2] / spacing).floor() * spacing
    } else {
        0.0
    };
    Grid {
        z_m: z,
        centre_m: [snap(0.5 * (lo[0] + hi[0])), snap(0.5 * (lo[1] + hi[1]))],
        spacing_m: spacing,
        cells,
    }
}
