//! Timing of the escape network for `make bench-snn` (the Nengo peer runs the
//! same network in `benches/peers/nengo_escape.py`).
//!
//! `cargo run -p snn --release --example escape_bench -- N [HOLD_S]` prints one
//! JSON line: build time, the sequential run (one thread, the strikes one
//! after another as Nengo runs them) and the batched run (the 39 strikes as
//! independent trials in parallel), with the MAE of each. Each time is
//! measured as wall time and as CPU time (the process's for the build and
//! the batch, which use all threads; the thread's for the sequential run),
//! the best of 20 builds and 3 runs for networks up to 1000 neurons per
//! stage.

use std::time::Instant;

use cpu_time::{ProcessTime, ThreadTime};

use snn::SnnError;
use snn::escape::{EscapeConfig, EscapeNetwork, benchmark_strikes_deg};

fn main() -> Result<(), SnnError> {
    let mut args = std::env::args().skip(1);
    let n = snn::checked_count(
        "neurons",
        args.next().and_then(|s| s.parse().ok()).unwrap_or(100),
    )?;
    let hold_s: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(0.4);
    let config = EscapeConfig {
        neurons_per_stage: n,
        hold_s,
        ..EscapeConfig::default()
    };
    let strikes = benchmark_strikes_deg();
    // The machine is shared: report the best of a few repetitions (as the
    // Nengo script does) for small networks.
    let repeats = if n <= 1000 { 20 } else { 1 };
    let (mut build_wall_s, mut build_cpu_s) = (f64::INFINITY, f64::INFINITY);
    let mut built = None;
    for _ in 0..repeats {
        let (t0, c0) = (Instant::now(), ProcessTime::now());
        let net = EscapeNetwork::build(&config)?;
        build_wall_s = build_wall_s.min(t0.elapsed().as_secs_f64());
        build_cpu_s = build_cpu_s.min(c0.elapsed().as_secs_f64());
        built = Some(net);
    }
    let mut net = built.expect("at least one build");

    // Sequential, single thread: one simulator, the cerci input steps
    // through the strikes like the Nengo script's input node.
    net.present_in_sequence(&strikes)?;
    let probe = net.pivot_probe();
    let sim = net.simulator_mut();
    let duration_s = hold_s * strikes.len() as f64;
    let (mut seq_wall_s, mut seq_cpu_s) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats.min(3) {
        sim.reset();
        let (t1, c1) = (Instant::now(), ThreadTime::now());
        sim.run(duration_s)?;
        seq_wall_s = seq_wall_s.min(t1.elapsed().as_secs_f64());
        seq_cpu_s = seq_cpu_s.min(c1.elapsed().as_secs_f64());
    }
    let data = sim.data(probe)?;
    let per = data.len() / strikes.len();
    let mut seq_abs = 0.0;
    for (k, s) in strikes.iter().enumerate() {
        let w = &data[k * per + per / 2..(k + 1) * per];
        seq_abs += (w.iter().sum::<f64>() / w.len() as f64 * 180.0 + s).abs();
    }
    let seq_mae_deg = seq_abs / strikes.len() as f64;

    let (mut batch_wall_s, mut batch_cpu_s) = (f64::INFINITY, f64::INFINITY);
    let mut eval = None;
    for _ in 0..repeats.min(3) {
        let (t2, c2) = (Instant::now(), ProcessTime::now());
        eval = Some(net.evaluate(&strikes)?);
        batch_wall_s = batch_wall_s.min(t2.elapsed().as_secs_f64());
        batch_cpu_s = batch_cpu_s.min(c2.elapsed().as_secs_f64());
    }
    let eval = eval.expect("at least one run");
    println!(
        "{{\"neurons_per_stage\": {n}, \"simulated_s\": {duration_s}, \"build_wall_s\": {build_wall_s}, \
         \"build_cpu_s\": {build_cpu_s}, \"run_wall_s\": {seq_wall_s}, \"run_cpu_s\": {seq_cpu_s}, \
         \"mae_deg\": {seq_mae_deg}, \"batch_wall_s\": {batch_wall_s}, \"batch_cpu_s\": {batch_cpu_s}, \
         \"batch_mae_deg\": {}, \"threads\": {}}}",
        eval.mae_deg,
        rayon::current_num_threads()
    );
    Ok(())
}
