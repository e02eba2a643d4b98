//! Small fixed-size math over a generic [`Scalar`]: 3-vectors, 3x3 matrices, and Featherstone
//! spatial algebra with motion and force vectors ordered `[angular; linear]`.
//!
//! Everything is `Copy` arrays so hot loops allocate nothing and the same code runs on dual
//! numbers.

use crate::scalar::Scalar;

/// A 3-vector.
pub type V3<T> = [T; 3];
/// A 3x3 matrix, row-major (`m[row][col]`).
pub type M3<T> = [[T; 3]; 3];
/// A spatial vector `[angular; linear]` (a twist, an acceleration, or a wrench `[moment; force]`).
pub type V6<T> = [T; 6];

#[inline]
pub(crate) fn zero3<T: Scalar>() -> V3<T> {
    [T::zero(); 3]
}
#[inline]
pub(crate) fn zero6<T: Scalar>() -> V6<T> {
    [T::zero(); 6]
}
#[inline]
pub(crate) fn eye3<T: Scalar>() -> M3<T> {
    let (o, z) = (T::one(), T::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}
#[inline]
pub(crate) fn lift3<T: Scalar>(v: &[f64; 3]) -> V3<T> {
    [T::cst(v[0]), T::cst(v[1]), T::cst(v[2])]
}
#[inline]
pub(crate) fn lift33<T: Scalar>(m: &[[f64; 3]; 3]) -> M3<T> {
    [lift3(&m[0]), lift3(&m[1]), lift3(&m[2])]
}
#[inline]
pub(crate) fn add3<T: Scalar>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn sub3<T: Scalar>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn scale3<T: Scalar>(a: &V3<T>, s: T) -> V3<T> {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub(crate) fn cross<T: Scalar>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn dot3<T: Scalar>(a: &V3<T>, b: &V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `m v`.
#[inline]
pub(crate) fn mv<T: Scalar>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    [dot3(&m[0], v), dot3(&m[1], v), dot3(&m[2], v)]
}
/// `m^T v`.
#[inline]
pub(crate) fn mtv<T: Scalar>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}
/// `a b`.
#[inline]
pub(crate) fn mm<T: Scalar>(a: &M3<T>, b: &M3<T>) -> M3<T> {
    let mut r = [[T::zero(); 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    r
}
/// A 3x3 `f64` matrix times a generic vector.
#[inline]
pub(crate) fn mv_f<T: Scalar>(m: &[[f64; 3]; 3], v: &V3<T>) -> V3<T> {
    [
        v[0] * m[0][0] + v[1] * m[0][1] + v[2] * m[0][2],
        v[0] * m[1][0] + v[1] * m[1][1] + v[2] * m[1][2],
        v[0] * m[2][0] + v[1] * m[2][1] + v[2] * m[2][2],
    ]
}

#[inline]
pub(crate) fn ang<T: Copy>(v: &V6<T>) -> V3<T> {
    [v[0], v[1], v[2]]
}
#[inline]
pub(crate) fn lin<T: Copy>(v: &V6<T>) -> V3<T> {
    [v[3], v[4], v[5]]
}
#[inline]
pub(crate) fn join<T: Copy>(a: V3<T>, l: V3<T>) -> V6<T> {
    [a[0], a[1], a[2], l[0], l[1], l[2]]
}
#[inline]
pub(crate) fn add6<T: Scalar>(a: &V6<T>, b: &V6<T>) -> V6<T> {
    let mut r = *a;
    for i in 0..6 {
        r[i] += b[i];
    }
    r
}
#[inline]
pub(crate) fn dot6<T: Scalar>(a: &V6<T>, b: &V6<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Motion transform child -> parent for the pose `w` of the child in the parent:
/// `[R m_w; R m_v + p x R m_w]`.
#[inline]
pub(crate) fn motion_to_parent(w: &Pose<f64>, m: &V6<f64>) -> V6<f64> {
    let r = &w.r;
    let a = [
        r[0][0] * m[0] + r[0][1] * m[1] + r[0][2] * m[2],
        r[1][0] * m[0] + r[1][1] * m[1] + r[1][2] * m[2],
        r[2][0] * m[0] + r[2][1] * m[1] + r[2][2] * m[2],
    ];
    let p = &w.p;
    [
        a[0],
        a[1],
        a[2],
        r[0][0] * m[3] + r[0][1] * m[4] + r[0][2] * m[5] + (p[1] * a[2] - p[2] * a[1]),
        r[1][0] * m[3] + r[1][1] * m[4] + r[1][2] * m[5] + (p[2] * a[0] - p[0] * a[2]),
        r[2][0] * m[3] + r[2][1] * m[4] + r[2][2] * m[5] + (p[0] * a[1] - p[1] * a[0]),
    ]
}

/// `a . b` summed pairwise (a short dependency chain; the order differs from
/// [`dot6`] only in rounding).
#[inline]
pub(crate) fn dot6p(a: &V6<f64>, b: &V6<f64>) -> f64 {
    ((a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3])) + (a[4] * b[4] + a[5] * b[5])
}

/// `a . b[..3]` summed pairwise.
#[inline]
pub(crate) fn dot3p(a: &V3<f64>, b: &V6<f64>) -> f64 {
    (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]
}

/// `y += s x`.
#[inline]
pub(crate) fn axpy6(y: &mut V6<f64>, s: f64, x: &V6<f64>) {
    for k in 0..6 {
        y[k] += s * x[k];
    }
}

/// Force transform parent -> child for the pose `w` of the child in the parent (the inverse of
/// [`crate::spatial::Pose::force_to_parent`]): `[R^T (n - p x f); R^T f]`.
#[inline]
pub(crate) fn force_to_child(w: &Pose<f64>, f: &V6<f64>) -> V6<f64> {
    let fl = [f[3], f[4], f[5]];
    let pf = cross(&w.p, &fl);
    let nn = [f[0] - pf[0], f[1] - pf[1], f[2] - pf[2]];
    let a = mtv(&w.r, &nn);
    let b = mtv(&w.r, &fl);
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// A rigid placement: the pose of a child frame in its parent, `x_parent = r x_child + p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T> {
    /// Rotation, child axes in parent coordinates.
    pub r: M3<T>,
    /// Child origin in parent coordinates \[m\].
    pub p: V3<T>,
}

impl<T: Scalar> Pose<T> {
    /// The identity placement.
    pub fn identity() -> Self {
        Pose {
            r: eye3(),
            p: zero3(),
        }
    }
    /// `self * other`: the pose of `other`'s child in `self`'s parent.
    #[inline]
    pub fn compose(&self, other: &Pose<T>) -> Pose<T> {
        Pose {
            r: mm(&self.r, &other.r),
            p: add3(&self.p, &mv(&self.r, &other.p)),
        }
    }
    /// Apply to a point of the child frame.
    #[inline]
    pub fn transform_point(&self, x: &V3<T>) -> V3<T> {
        add3(&self.p, &mv(&self.r, x))
    }
    /// Motion transform parent -> child: `X = [[R^T, 0], [-R^T [p]x, R^T]]`.
    #[inline]
    pub fn motion_to_child(&self, m: &V6<T>) -> V6<T> {
        let w = ang(m);
        let v = lin(m);
        let wc = mtv(&self.r, &w);
        let vc = mtv(&self.r, &sub3(&v, &cross(&self.p, &w)));
        join(wc, vc)
    }
    /// Force transform child -> parent: `X^T f`.
    #[inline]
    pub fn force_to_parent(&self, f: &V6<T>) -> V6<T> {
        let n = mv(&self.r, &ang(f));
        let fl = mv(&self.r, &lin(f));
        join(add3(&n, &cross(&self.p, &fl)), fl)
    }
}

/// Motion cross product `v xm m = [w x mw; vl x mw + w x ml]`.
#[inline]
pub(crate) fn cross_motion<T: Scalar>(v: &V6<T>, m: &V6<T>) -> V6<T> {
    let w = ang(v);
    let vl = lin(v);
    let mw = ang(m);
    let ml = lin(m);
    join(cross(&w, &mw), add3(&cross(&vl, &mw), &cross(&w, &ml)))
}
/// Force cross product `v xf f = [w x n + vl x fl; w x fl]`.
#[inline]
pub(crate) fn cross_force<T: Scalar>(v: &V6<T>, f: &V6<T>) -> V6<T> {
    let w = ang(v);
    let vl = lin(v);
    let n = ang(f);
    let fl = lin(f);
    join(add3(&cross(&w, &n), &cross(&vl, &fl)), cross(&w, &fl))
}

/// Rigid-body inertia expressed in a body frame: mass, centre of mass and rotational inertia
/// about the centre of mass (all in that frame's axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the frame \[m\].
    pub com: [f64; 3],
    /// Rotational inertia about the centre of mass, in the frame's axes \[kg m^2\].
    pub inertia_com: [[f64; 3]; 3],
}

impl Inertia {
    /// No mass.
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        com: [0.0; 3],
        inertia_com: [[0.0; 3]; 3],
    };

    /// Spatial inertia times a motion: `I [w; v] = [Ic w + c x l; l]` with `l = m (v + w x c)`.
    #[inline]
    pub(crate) fn apply<T: Scalar>(&self, m: &V6<T>) -> V6<T> {
        let w = ang(m);
        let v = lin(m);
        let c: V3<T> = lift3(&self.com);
        let l = scale3(&add3(&v, &cross(&w, &c)), T::cst(self.mass));
        let n = add3(&mv_f(&self.inertia_com, &w), &cross(&c, &l));
        join(n, l)
    }

    /// The inertia of `self` and `other` lumped into one body (both in the same frame).
    pub fn combine(&self, other: &Inertia) -> Inertia {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Inertia::ZERO;
        }
        let mut com = [0.0; 3];
        for (i, c) in com.iter_mut().enumerate() {
            *c = (self.mass * self.com[i] + other.mass * other.com[i]) / m;
        }
        let mut ic = [[0.0; 3]; 3];
        for part in [self, other] {
            let d = [
                part.com[0] - com[0],
                part.com[1] - com[1],
                part.com[2] - com[2],
            ];
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    ic[i][j] += part.inertia_com[i][j] + part.mass * (dd * delta - d[i] * d[j]);
                }
            }
        }
        Inertia {
            mass: m,
            com,
            inertia_com: ic,
        }
    }

    /// This inertia expressed in a parent frame, given the pose of its frame in the parent.
    pub fn transformed(&self, pose: &Pose<f64>) -> Inertia {
        let com = pose.transform_point(&self.com);
        let ic = mm(&mm(&pose.r, &self.inertia_com), &transpose(&pose.r));
        Inertia {
            mass: self.mass,
            com,
            inertia_com: ic,
        }
    }
}

/// Transpose of a 3x3 matrix.
#[inline]
pub(crate) fn transpose<T: Scalar>(m: &M3<T>) -> M3<T> {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// Rotation matrix from a unit axis and an angle \[rad\] (Rodrigues).
pub fn axis_angle(axis: &[f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let (x, y, z) = (axis[0] / n, axis[1] / n, axis[2] / n);
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}

/// Rotation matrix from roll, pitch, yaw \[rad\]: `Rz(yaw) Ry(pitch) Rx(roll)` (the URDF convention).
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let rx = axis_angle(&[1.0, 0.0, 0.0], roll);
    let ry = axis_angle(&[0.0, 1.0, 0.0], pitch);
    let rz = axis_angle(&[0.0, 0.0, 1.0], yaw);
    mm(&rz, &mm(&ry, &rx))
}
