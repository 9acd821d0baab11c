//! 1000 episodes of Q-learning on the paper's maze (the issue's < 10 ms goal).

use criterion::{Criterion, criterion_group, criterion_main};
use qmaze::{Config, Maze, ReferenceRewards, train};
use std::hint::black_box;

fn bench_train(c: &mut Criterion) {
    let maze = Maze::paper();
    let rewards = ReferenceRewards::default();
    let mut seed = 0;
    c.bench_function("train_1000_episodes_paper_maze", |b| {
        b.iter(|| {
            seed += 1;
            let cfg = Config {
                seed,
                ..Config::default()
            };
            black_box(train(&maze, &cfg, &rewards).expect("valid config"))
        })
    });
}

criterion_group!(benches, bench_train);
criterion_main!(benches);
