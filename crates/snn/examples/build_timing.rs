//! Best-of-N build time of the default escape network (for profiling).
//!
//! `cargo run -p snn --release --example build_timing -- [REPEATS]`

use std::time::Instant;

use snn::escape::{EscapeConfig, EscapeNetwork};

fn main() -> Result<(), snn::SnnError> {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        let net = EscapeNetwork::build(&EscapeConfig::default())?;
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(net);
    }
    println!("best build of {repeats}: {:.3} ms", best * 1e3);
    Ok(())
}
