//! Where the decoder solve spends its time for one large ensemble.
//!
//! `cargo run -p snn --release --example solver_timing -- N`

use std::time::Instant;

use nalgebra::{DMatrix, linalg::Cholesky};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let m = 2 * n;
    let a = DMatrix::<f64>::from_fn(n, m, |i, k| {
        ((i * 31 + k * 17) % 97) as f64 + (i == k % n) as u8 as f64 * 50.0
    });
    let t = Instant::now();
    let at = a.transpose();
    let mut g = &a * &at;
    let t_gemm = t.elapsed().as_secs_f64();
    for i in 0..n {
        g[(i, i)] += 1e4;
    }
    let t = Instant::now();
    let c = Cholesky::new(g).unwrap();
    let t_chol = t.elapsed().as_secs_f64();
    println!(
        "n {n}: gram {t_gemm:.2} s ({:.1} GFLOP/s), cholesky {t_chol:.2} s",
        2.0 * (n * n * m) as f64 / t_gemm / 1e9
    );
    std::hint::black_box(c);
}
