//! Trains the escape network from random weights with an MAE loss (the
//! paper's procedure) and evaluates it spiking on the 39 benchmark strikes.
//!
//! `cargo run -p snn --release --example train_escape -- [EPOCHS] [SAMPLES]`

use std::time::Instant;

use snn::SnnError;
use snn::escape::{EscapeConfig, EscapeNetwork, benchmark_strikes_deg};
use snn::train::TrainConfig;

fn main() -> Result<(), SnnError> {
    let mut args = std::env::args().skip(1);
    let epochs = args.next().and_then(|s| s.parse().ok()).unwrap_or(1500);
    let samples = args.next().and_then(|s| s.parse().ok()).unwrap_or(256);
    let mut net = EscapeNetwork::build(&EscapeConfig::default())?;
    let t0 = Instant::now();
    let report = net.train(
        samples,
        &TrainConfig {
            epochs,
            ..TrainConfig::default()
        },
    )?;
    let train_s = t0.elapsed().as_secs_f64();
    let eval = net.evaluate(&benchmark_strikes_deg())?;
    let first = report.loss.first().copied().unwrap_or(f64::NAN) * 180.0;
    let last = report.loss.last().copied().unwrap_or(f64::NAN) * 180.0;
    println!(
        "rate-model MAE {first:.2} -> {last:.3} deg in {epochs} epochs ({train_s:.2} s); spiking MAE {:.3} deg, turns away {:.0} %",
        eval.mae_deg,
        100.0 * eval.share_turns_away
    );
    Ok(())
}
