//! Problems from the Hock–Schittkowski collection.

use crate::TestCase;
use crate::fn_problem::{FnProblem, none};

/// Hock–Schittkowski 71.
pub fn hs71() -> TestCase {
    let p = FnProblem {
        n: 4,
        mi: 1,
        me: 1,
        lb: vec![1.0; 4],
        ub: vec![5.0; 4],
        f: |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        df: |x, d| {
            d[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            d[1] = x[0] * x[3];
            d[2] = x[0] * x[3] + 1.0;
            d[3] = x[0] * (x[0] + x[1] + x[2]);
        },
        g: |x, g| g[0] = 25.0 - x[0] * x[1] * x[2] * x[3],
        jg: |x, j| {
            j[0] = -x[1] * x[2] * x[3];
            j[1] = -x[0] * x[2] * x[3];
            j[2] = -x[0] * x[1] * x[3];
            j[3] = -x[0] * x[1] * x[2];
        },
        h: |x, h| h[0] = x.iter().map(|v| v * v).sum::<f64>() - 40.0,
        jh: |x, j| {
            for i in 0..4 {
                j[i] = 2.0 * x[i];
            }
        },
        hess: |x, s, l, m, hs| {
            let mut a = [[0.0; 4]; 4];
            a[0][0] = 2.0 * x[3];
            a[0][1] = x[3];
            a[0][2] = x[3];
            a[0][3] = 2.0 * x[0] + x[1] + x[2];
            a[1][3] = x[0];
            a[2][3] = x[0];
            let mut gq = [[0.0; 4]; 4];
            gq[0][1] = -x[2] * x[3];
            gq[0][2] = -x[1] * x[3];
            gq[0][3] = -x[1] * x[2];
            gq[1][2] = -x[0] * x[3];
            gq[1][3] = -x[0] * x[2];
            gq[2][3] = -x[0] * x[1];
            for i in 0..4 {
                for j in i..4 {
                    let v = s * a[i][j] + l[0] * gq[i][j] + if i == j { 2.0 * m[0] } else { 0.0 };
                    hs[i * 4 + j] = v;
                    hs[j * 4 + i] = v;
                }
            }
        },
    };
    TestCase {
        name: "hs71",
        problem: Box::new(p),
        x0: vec![1.0, 5.0, 5.0, 1.0],
        x_star: vec![1.0, 4.742_999_63, 3.821_149_98, 1.379_408_29],
        f_star: 17.014_017_289,
    }
}

/// Hock–Schittkowski 35.
pub fn hs35() -> TestCase {
    let p = FnProblem {
        n: 3,
        mi: 1,
        me: 0,
        lb: vec![0.0; 3],
        ub: vec![f64::INFINITY; 3],
        f: |x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        },
        df: |x, d| {
            d[0] = -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2];
            d[1] = -6.0 + 4.0 * x[1] + 2.0 * x[0];
            d[2] = -4.0 + 2.0 * x[2] + 2.0 * x[0];
        },
        g: |x, g| g[0] = x[0] + x[1] + 2.0 * x[2] - 3.0,
        jg: |_, j| j.copy_from_slice(&[1.0, 1.0, 2.0]),
        h: none,
        jh: none,
        hess: |_, s, _, _, h| {
            let a = [4.0, 2.0, 2.0, 2.0, 4.0, 0.0, 2.0, 0.0, 2.0];
            for i in 0..9 {
                h[i] = s * a[i];
            }
        },
    };
    TestCase {
        name: "hs35",
        problem: Box::new(p),
        x0: vec![0.5; 3],
        x_star: vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
        f_star: 1.0 / 9.0,
    }
}

/// Hock–Schittkowski 21 (start moved inside the bounds).
pub fn hs21() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 1,
        me: 0,
        lb: vec![2.0, -50.0],
        ub: vec![50.0, 50.0],
        f: |x| 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        df: |x, d| {
            d[0] = 0.02 * x[0];
            d[1] = 2.0 * x[1];
        },
        g: |x, g| g[0] = 10.0 - 10.0 * x[0] + x[1],
        jg: |_, j| j.copy_from_slice(&[-10.0, 1.0]),
        h: none,
        jh: none,
        hess: |_, s, _, _, h| h.copy_from_slice(&[0.02 * s, 0.0, 0.0, 2.0 * s]),
    };
    TestCase {
        name: "hs21",
        problem: Box::new(p),
        x0: vec![3.0, -1.0],
        x_star: vec![2.0, 0.0],
        f_star: -99.96,
    }
}

/// Hock–Schittkowski 76.
pub fn hs76() -> TestCase {
    let p = FnProblem {
        n: 4,
        mi: 3,
        me: 0,
        lb: vec![0.0; 4],
        ub: vec![f64::INFINITY; 4],
        f: |x| {
            x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2]
                + x[2] * x[3]
                - x[0]
                - 3.0 * x[1]
                + x[2]
                - x[3]
        },
        df: |x, d| {
            d[0] = 2.0 * x[0] - x[2] - 1.0;
            d[1] = x[1] - 3.0;
            d[2] = 2.0 * x[2] - x[0] + x[3] + 1.0;
            d[3] = x[3] + x[2] - 1.0;
        },
        g: |x, g| {
            g[0] = x[0] + 2.0 * x[1] + x[2] + x[3] - 5.0;
            g[1] = 3.0 * x[0] + x[1] + 2.0 * x[2] - x[3] - 4.0;
            g[2] = 1.5 - x[1] - 4.0 * x[2];
        },
        jg: |_, j| {
            j.copy_from_slice(&[
                1.0, 2.0, 1.0, 1.0, //
                3.0, 1.0, 2.0, -1.0, //
                0.0, -1.0, -4.0, 0.0,
            ])
        },
        h: none,
        jh: none,
        hess: |_, s, _, _, h| {
            let a = [
                2.0, 0.0, -1.0, 0.0, //
                0.0, 1.0, 0.0, 0.0, //
                -1.0, 0.0, 2.0, 1.0, //
                0.0, 0.0, 1.0, 1.0,
            ];
            for i in 0..16 {
                h[i] = s * a[i];
            }
        },
    };
    TestCase {
        name: "hs76",
        problem: Box::new(p),
        x0: vec![0.5; 4],
        x_star: vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0],
        f_star: -4.681_818_181_818_182,
    }
}

/// Hock–Schittkowski 6.
pub fn hs6() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 0,
        me: 1,
        lb: vec![f64::NEG_INFINITY; 2],
        ub: vec![f64::INFINITY; 2],
        f: |x| (1.0 - x[0]) * (1.0 - x[0]),
        df: |x, d| {
            d[0] = -2.0 * (1.0 - x[0]);
            d[1] = 0.0;
        },
        g: none,
        jg: none,
        h: |x, h| h[0] = 10.0 * (x[1] - x[0] * x[0]),
        jh: |x, j| {
            j[0] = -20.0 * x[0];
            j[1] = 10.0;
        },
        hess: |_, s, _, m, h| h.copy_from_slice(&[2.0 * s - 20.0 * m[0], 0.0, 0.0, 0.0]),
    };
    TestCase {
        name: "hs6",
        problem: Box::new(p),
        x0: vec![-1.2, 1.0],
        x_star: vec![1.0, 1.0],
        f_star: 0.0,
    }
}

/// Hock–Schittkowski 7.
pub fn hs7() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 0,
        me: 1,
        lb: vec![f64::NEG_INFINITY; 2],
        ub: vec![f64::INFINITY; 2],
        f: |x| (1.0 + x[0] * x[0]).ln() - x[1],
        df: |x, d| {
            d[0] = 2.0 * x[0] / (1.0 + x[0] * x[0]);
            d[1] = -1.0;
        },
        g: none,
        jg: none,
        h: |x, h| {
            let a = 1.0 + x[0] * x[0];
            h[0] = a * a + x[1] * x[1] - 4.0;
        },
        jh: |x, j| {
            j[0] = 4.0 * x[0] * (1.0 + x[0] * x[0]);
            j[1] = 2.0 * x[1];
        },
        hess: |x, s, _, m, h| {
            let a = 1.0 + x[0] * x[0];
            let f00 = (2.0 - 2.0 * x[0] * x[0]) / (a * a);
            h.copy_from_slice(&[
                s * f00 + m[0] * (4.0 + 12.0 * x[0] * x[0]),
                0.0,
                0.0,
                2.0 * m[0],
            ]);
        },
    };
    TestCase {
        name: "hs7",
        problem: Box::new(p),
        x0: vec![2.0, 2.0],
        x_star: vec![0.0, 3f64.sqrt()],
        f_star: -(3f64.sqrt()),
    }
}
