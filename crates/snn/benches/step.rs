//! Per-step cost of the escape network (4 x 100 LIF by default) and of its
//! decoder build, for profiling: `cargo bench -p snn --bench step`, or
//! `perf record -g target/release/deps/step-* --bench --profile-time 5`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use snn::Signal;
use snn::escape::{EscapeConfig, EscapeNetwork, benchmark_strikes_deg};

fn step(c: &mut Criterion) {
    let mut net = EscapeNetwork::build(&EscapeConfig::default()).expect("builds");
    let strikes = Arc::new(benchmark_strikes_deg());
    let cerci = net.cerci();
    let sim = net.simulator_mut();
    // The bench's sequential input: each strike held 0.4 s, one after another.
    sim.set_input(
        cerci,
        Signal::Function(Arc::new(move |t, out: &mut [f64]| {
            let k = ((t / 0.4) as usize) % strikes.len();
            out[0] = strikes[k] / 180.0;
        })),
    )
    .expect("input");
    // From a reset each time, so the probe's recording stays 1000 rows long.
    c.bench_function("escape 4x100: reset + 1000 steps", |b| {
        b.iter(|| {
            let sim = black_box(&mut *sim);
            sim.reset();
            sim.run_steps(1000);
        })
    });
    c.bench_function("escape 4x100: build", |b| {
        b.iter(|| EscapeNetwork::build(black_box(&EscapeConfig::default())).expect("builds"))
    });
}

criterion_group!(benches, step);
criterion_main!(benches);
