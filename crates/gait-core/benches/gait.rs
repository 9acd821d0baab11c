//! ns per full 6-leg engine tick and per oscillator-only tick, at flygym's
//! CPG time step (1e-4 s). `make bench-gait` runs this next to flygym's
//! `CPGNetwork.step` and prints the ratios.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gait_core::{BodyCommand, EngineConfig, Gait, GaitEngine, Inputs, Oscillators};

const DT_S: f32 = 1e-4;

fn ticks(c: &mut Criterion) {
    let mut group = c.benchmark_group("gait");

    let mut engine = GaitEngine::new(EngineConfig::default()).expect("default config is valid");
    let walk = Inputs::with_contacts(
        BodyCommand::new(0.08, 0.02, 0.3).expect("finite"),
        [true; 6],
    );
    // Walk into steady state first so the measured ticks include swings.
    for _ in 0..50_000 {
        engine.tick(DT_S, &walk).expect("walks");
    }
    group.bench_function("full_tick", |b| {
        b.iter(|| {
            let out = engine
                .tick(black_box(DT_S), black_box(&walk))
                .expect("walks");
            black_box(out.joint_angles_rad[0][0]);
        })
    });

    let offsets = Gait::tripod().offsets_cycles();
    let mut osc = Oscillators::new([0.1, 0.7, 0.3, 0.9, 0.5, 0.2], 1.6, 0.5).expect("valid");
    group.bench_function("oscillator_tick", |b| {
        b.iter(|| {
            let wrapped = osc.step(black_box(DT_S), black_box(12.0), black_box(&offsets));
            black_box(wrapped.is_ok());
        })
    });
    group.finish();
}

criterion_group!(benches, ticks);
criterion_main!(benches);
