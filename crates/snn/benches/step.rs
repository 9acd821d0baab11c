//! Per-step cost of the escape network (4 x 100 LIF by default) and of its
//! decoder build, for profiling: `cargo bench -p snn --bench step`, or
//! `perf record -g target/release/deps/step-* --bench --profile-time 5`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use snn::escape::{EscapeConfig, EscapeNetwork, benchmark_strikes_deg};

fn step(c: &mut Criterion) {
    let mut net = EscapeNetwork::build(&EscapeConfig::default()).expect("builds");
    // The bench's sequential input: each strike held 0.4 s, one after another.
    net.present_in_sequence(&benchmark_strikes_deg())
        .expect("input");
    let sim = net.simulator_mut();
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
