//! The camera of a view, the one definition the page, the still images and the browser test
//! share: an orbit around a target point, given by azimuth and elevation (degrees) and a
//! distance, looking at the target with world z up, and a vertical field of view. The page
//! builds three.js's `PerspectiveCamera` from the same numbers; [`Camera::project`] is the
//! pinhole projection that camera applies, so a point's pixel can be predicted here.

use serde::{Deserialize, Serialize};

use crate::error::ViewError;

/// An orbit camera.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// The point looked at (world frame) \[m\].
    pub target: [f64; 3],
    /// Direction from the target to the eye, measured in the world xy plane from +x toward +y
    /// \[deg\].
    pub azimuth_deg: f64,
    /// Angle of the eye above the target's horizontal plane \[deg\], in (-90, 90).
    pub elevation_deg: f64,
    /// Distance from the target to the eye \[m\].
    pub distance_m: f64,
    /// Vertical field of view \[deg\].
    pub fov_deg: f64,
}

/// Named camera directions (`--camera iso`).
pub const PRESETS: [(&str, f64, f64); 5] = [
    ("iso", -45.0, 30.0),
    ("front", -90.0, 8.0),
    ("side", 0.0, 8.0),
    ("back", 135.0, 25.0),
    ("top", -90.0, 89.0),
];

/// Field of view of the default camera \[deg\].
pub const DEFAULT_FOV_DEG: f64 = 40.0;

/// A camera request: a preset or angles, with the distance fitted to the scene when absent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Azimuth \[deg\].
    pub azimuth_deg: f64,
    /// Elevation \[deg\].
    pub elevation_deg: f64,
    /// Distance \[m\]; `None` fits the scene's bounds.
    pub distance_m: Option<f64>,
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            azimuth_deg: PRESETS[0].1,
            elevation_deg: PRESETS[0].2,
            distance_m: None,
        }
    }
}

impl std::str::FromStr for CameraSpec {
    type Err = ViewError;

    /// `az,el` or `az,el,dist` (degrees, degrees, metres), or a preset name: `iso`, `front`,
    /// `side`, `back`, `top`.
    fn from_str(s: &str) -> Result<Self, ViewError> {
        let s = s.trim();
        if let Some((_, az, el)) = PRESETS.iter().find(|(n, _, _)| *n == s) {
            return Ok(CameraSpec {
                azimuth_deg: *az,
                elevation_deg: *el,
                distance_m: None,
            });
        }
        let bad = |why: &str| {
            ViewError::setting(
                "camera",
                s,
                format!(
                    "{why}; expected az,el[,dist] (deg, deg, m) or one of {}",
                    PRESETS.map(|p| p.0).join(", ")
                ),
            )
        };
        let parts: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("not numbers"))?;
        if !(2..=3).contains(&parts.len()) {
            return Err(bad("two or three numbers"));
        }
        if parts.iter().any(|x| !x.is_finite()) {
            return Err(bad("not finite"));
        }
        if parts[1].abs() >= 90.0 {
            return Err(bad("the elevation must be inside (-90, 90) degrees"));
        }
        if parts.len() == 3 && parts[2] <= 0.0 {
            return Err(bad("the distance must be > 0"));
        }
        Ok(CameraSpec {
            azimuth_deg: parts[0],
            elevation_deg: parts[1],
            distance_m: parts.get(2).copied(),
        })
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

impl Camera {
    /// The camera of `spec` looking at the centre of the box `[lo, hi]`; without a distance,
    /// far enough that the box's bounding sphere fills 90 % of the vertical field of view.
    pub fn fit(spec: &CameraSpec, lo: [f64; 3], hi: [f64; 3]) -> Camera {
        let target = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
        let radius = 0.5 * dot(sub(hi, lo), sub(hi, lo)).sqrt();
        let fov = DEFAULT_FOV_DEG;
        let fit = radius.max(0.05) / (0.9 * (0.5 * fov).to_radians().sin());
        Camera {
            target,
            azimuth_deg: spec.azimuth_deg,
            elevation_deg: spec.elevation_deg,
            distance_m: spec.distance_m.unwrap_or(fit),
            fov_deg: fov,
        }
    }

    /// The eye's position \[m\]:
    /// `target + dist (cos el cos az, cos el sin az, sin el)`.
    pub fn eye(&self) -> [f64; 3] {
        let (az, el) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        let d = self.distance_m;
        [
            self.target[0] + d * el.cos() * az.cos(),
            self.target[1] + d * el.cos() * az.sin(),
            self.target[2] + d * el.sin(),
        ]
    }

    /// The camera's axes in the world: right, up, forward (unit vectors; forward points from
    /// the eye to the target, up is world z made orthogonal to it).
    pub fn basis(&self) -> [[f64; 3]; 3] {
        let f = unit(sub(self.target, self.eye()));
        let r = unit(cross(f, [0.0, 0.0, 1.0]));
        let u = cross(r, f);
        [r, u, f]
    }

    /// Distance of `p` in front of the eye along the viewing direction \[m\] (negative behind).
    pub fn depth(&self, p: [f64; 3]) -> f64 {
        dot(sub(p, self.eye()), self.basis()[2])
    }

    /// Pixel position `(x right, y down)` of the world point `p` in a `width` x `height` image
    /// (continuous coordinates: pixel `(i, j)` covers `[i, i + 1) x [j, j + 1)`), or `None`
    /// behind the eye. The vertical field of view spans the image height.
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        let [r, u, f] = self.basis();
        let d = sub(p, self.eye());
        let z = dot(d, f);
        if z <= 1e-9 {
            return None;
        }
        let t = (0.5 * self.fov_deg).to_radians().tan();
        let aspect = f64::from(width) / f64::from(height);
        let x = dot(d, r) / (z * t * aspect);
        let y = dot(d, u) / (z * t);
        Some([
            0.5 * (x + 1.0) * f64::from(width),
            0.5 * (1.0 - y) * f64::from(height),
        ])
    }

    /// Check the numbers: finite, distance and field of view positive, elevation inside
    /// (-90, 90) degrees.
    pub fn validate(&self) -> Result<(), ViewError> {
        let all = [
            self.target[0],
            self.target[1],
            self.target[2],
            self.azimuth_deg,
            self.elevation_deg,
            self.distance_m,
            self.fov_deg,
        ];
        if all.iter().any(|x| !x.is_finite()) {
            return Err(ViewError::setting(
                "camera",
                format!("{self:?}"),
                "not finite",
            ));
        }
        if self.elevation_deg.abs() >= 90.0 {
            return Err(ViewError::setting(
                "camera.elevation_deg",
                self.elevation_deg,
                "must be inside (-90, 90)",
            ));
        }
        if self.distance_m <= 0.0 || !(1.0..=170.0).contains(&self.fov_deg) {
            return Err(ViewError::setting(
                "camera",
                format!("distance {} m, fov {} deg", self.distance_m, self.fov_deg),
                "the distance must be > 0 and the field of view in [1, 170] degrees",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_centre_and_up_is_up() {
        let c = Camera {
            target: [0.1, -0.2, 0.3],
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
            distance_m: 2.0,
            fov_deg: 40.0,
        };
        let p = c.project(c.target, 800, 600).unwrap();
        assert!((p[0] - 400.0).abs() < 1e-9 && (p[1] - 300.0).abs() < 1e-9);
        let above = c.project([0.1, -0.2, 0.5], 800, 600).unwrap();
        assert!(above[1] < 300.0 && (above[0] - 400.0).abs() < 1e-9);
        // The top of the vertical field of view is the top row.
        let d = (c.depth(c.target)) * (20.0f64).to_radians().tan();
        let [_, u, _] = c.basis();
        let top: [f64; 3] = std::array::from_fn(|i| c.target[i] + d * u[i]);
        assert!(c.project(top, 800, 600).unwrap()[1].abs() < 1e-9);
        assert!((c.depth(c.target) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn specs_parse_and_bad_ones_are_refused() {
        let s: CameraSpec = "iso".parse().unwrap();
        assert_eq!(s.distance_m, None);
        let s: CameraSpec = "10, 20, 3".parse().unwrap();
        assert_eq!(
            (s.azimuth_deg, s.elevation_deg, s.distance_m),
            (10.0, 20.0, Some(3.0))
        );
        for bad in ["", "1", "1,2,3,4", "a,b", "0,90", "0,10,-1", "nan,1"] {
            assert!(bad.parse::<CameraSpec>().is_err(), "{bad}");
        }
    }
}
