//! Factor-and-solve of a 6x6 SPD matrix (the soft arm's mass matrix size) and an 18x18 one (the
//! planner horizon's Hessian): this crate's in-place kernel against nalgebra's `Cholesky`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn spd(n: usize) -> Vec<f64> {
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            a[i * n + j] = 1.0 / (1.0 + (i as f64 - j as f64).abs());
        }
        a[i * n + i] += n as f64;
    }
    a
}

fn bench(c: &mut Criterion) {
    for n in [6usize, 18] {
        let a = spd(n);
        let b: Vec<f64> = (0..n).map(|i| i as f64 + 1.0).collect();
        let mut l = vec![0.0; n * n];
        let mut x = vec![0.0; n];
        c.bench_function(&format!("dense_cholesky_solve_{n}"), |bn| {
            bn.iter(|| {
                l.copy_from_slice(black_box(&a));
                softplan_dense::cholesky_in_place(&mut l, n).unwrap();
                x.copy_from_slice(black_box(&b));
                softplan_dense::cholesky_solve(&l, n, &mut x);
                black_box(&x);
            })
        });
        let m = nalgebra::DMatrix::from_row_slice(n, n, &a);
        let bv = nalgebra::DVector::from_column_slice(&b);
        c.bench_function(&format!("nalgebra_cholesky_solve_{n}"), |bn| {
            bn.iter(|| {
                let ch = black_box(&m).clone().cholesky().unwrap();
                black_box(ch.solve(black_box(&bv)));
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
