//! A fixed number of steps of the escape network for profilers and counters:
//! `perf stat -e cycles:u,instructions:u target/release/examples/step_profile 100 100000`
//! (neurons per stage, steps; the strikes change every 400 steps as in the bench).

use std::time::Instant;

use snn::SnnError;
use snn::escape::{EscapeConfig, EscapeNetwork, benchmark_strikes_deg};

fn main() -> Result<(), SnnError> {
    let mut args = std::env::args().skip(1);
    let n = snn::checked_count(
        "neurons",
        args.next().and_then(|s| s.parse().ok()).unwrap_or(100),
    )?;
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let mut net = EscapeNetwork::build(&EscapeConfig {
        neurons_per_stage: n,
        ..EscapeConfig::default()
    })?;
    net.present_in_sequence(&benchmark_strikes_deg())?;
    let sim = net.simulator_mut();
    let t0 = Instant::now();
    sim.run_steps(steps);
    let wall_s = t0.elapsed().as_secs_f64();
    println!(
        "{steps} steps of 4 x {n}: {:.3} us per step (wall)",
        wall_s / steps as f64 * 1e6
    );
    Ok(())
}
