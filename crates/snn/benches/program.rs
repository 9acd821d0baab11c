//! A Nengo operator program's LIF populations on one thread and on two
//! (`Program::set_threads`): the step of the escape network's populations
//! at 4 x 5000 (Nengo's optimizer merges them into populations of 5000 and
//! 15,000 neurons). `cargo bench -p snn --bench program`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use snn::error::SnnError;
use snn::program::{BaseSpec, HostIo, NeuronKind, OpSpec, Program, ProgramSpec, ViewSpec};

fn base(init: Vec<f64>) -> BaseSpec {
    BaseSpec {
        init,
        readonly: false,
    }
}

/// Populations of `sizes` neurons with input currents spread from silent
/// to fast firing (Nengo's default LIF).
fn populations(sizes: &[usize]) -> ProgramSpec {
    let mut bases = vec![base(vec![0.0]), base(vec![0.0])];
    let mut ops = vec![OpSpec::TimeUpdate {
        step: ViewSpec::scalar(0, 0),
        time: ViewSpec::scalar(1, 0),
    }];
    for &n in sizes {
        let b = bases.len();
        let j = (0..n)
            .map(|i| -1.0 + 8.0 * ((i as f64 * 0.618_033_988_75) % 1.0))
            .collect();
        bases.extend([
            base(j),
            base(vec![0.0; n]),
            base(vec![0.0; n]),
            base(vec![0.0; n]),
        ]);
        ops.push(OpSpec::Neurons {
            kind: NeuronKind::Lif {
                tau_rc: 0.02,
                tau_ref: 0.002,
                min_voltage: 0.0,
                amplitude: 1.0,
            },
            j: ViewSpec::range(b, 0, n),
            output: ViewSpec::range(b + 1, 0, n),
            voltage: Some(ViewSpec::range(b + 2, 0, n)),
            refractory: Some(ViewSpec::range(b + 3, 0, n)),
        });
    }
    ProgramSpec {
        dt: 0.001,
        bases,
        ops,
        probes: Vec::new(),
        step: ViewSpec::scalar(0, 0),
    }
}

fn no_host(_: usize, _: &mut HostIo) -> Result<(), SnnError> {
    Ok(())
}

fn lif(c: &mut Criterion) {
    for threads in [1, 2] {
        let mut p = Program::new(populations(&[5000, 15000])).expect("valid program");
        p.set_threads(threads).expect("threads >= 1");
        c.bench_function(
            &format!("LIF 5000 + 15000, 100 steps, {threads} thread(s)"),
            |b| b.iter(|| black_box(&mut p).run_steps(100, no_host).expect("runs")),
        );
    }
}

criterion_group!(benches, lif);
criterion_main!(benches);
