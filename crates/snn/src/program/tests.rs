//! Each native op against hand-computed values, and malformed programs.

use super::*;

const DT: f64 = 0.001;

fn base(init: &[f64]) -> BaseSpec {
    BaseSpec {
        init: init.to_vec(),
        readonly: false,
    }
}

fn ro(init: &[f64]) -> BaseSpec {
    BaseSpec {
        init: init.to_vec(),
        readonly: true,
    }
}

/// Bases 0 (step) and 1 (time), then `extra`; the ops after a TimeUpdate.
fn program(extra: Vec<BaseSpec>, ops: Vec<OpSpec>, probes: Vec<ProbeSpec>) -> ProgramSpec {
    let mut bases = vec![base(&[0.0]), base(&[0.0])];
    bases.extend(extra);
    let mut all = vec![OpSpec::TimeUpdate {
        step: ViewSpec::scalar(0, 0),
        time: ViewSpec::scalar(1, 0),
    }];
    all.extend(ops);
    ProgramSpec {
        dt: DT,
        bases,
        ops: all,
        probes,
        step: ViewSpec::scalar(0, 0),
    }
}

fn no_host(_: usize, _: &mut HostIo) -> Result<(), SnnError> {
    panic!("no host op in this program")
}

fn run(spec: ProgramSpec, steps: u64) -> Program {
    let mut p = Program::new(spec).expect("valid program");
    p.run_steps(steps, no_host).expect("runs");
    p
}

fn bad_problem(spec: ProgramSpec) -> String {
    match Program::new(spec) {
        Err(SnnError::BadProgram { op, problem }) => format!("{op}: {problem}"),
        other => panic!("expected BadProgram, got {other:?}"),
    }
}

#[test]
fn time_update_counts_steps_and_time() {
    let p = run(program(vec![], vec![], vec![]), 3);
    assert_eq!(p.base(0).unwrap(), &[3.0]);
    // Nengo: time = step * dt.
    assert_eq!(p.base(1).unwrap(), &[3.0 * DT]);
    assert_eq!(p.n_steps(), 3.0);
}

#[test]
fn reset_then_dot_inc_is_a_matrix_vector_product() {
    // y = 0; y += [[1, 2], [3, 4]] @ [1, 10] -> [21, 43], every step anew.
    let spec = program(
        vec![
            base(&[5.0, 5.0]),
            ro(&[1.0, 2.0, 3.0, 4.0]),
            base(&[1.0, 10.0]),
        ],
        vec![
            OpSpec::Reset {
                dst: ViewSpec::range(2, 0, 2),
                value: 0.0,
            },
            OpSpec::DotInc {
                a: ViewSpec::dense(3, 0, &[2, 2]),
                x: ViewSpec::range(4, 0, 2),
                y: ViewSpec::range(2, 0, 2),
            },
        ],
        vec![],
    );
    let p = run(spec, 2);
    assert_eq!(p.base(2).unwrap(), &[21.0, 43.0]);
}

#[test]
fn dot_inc_with_a_transposed_view_and_a_scalar() {
    // A^T as strides (1, 2) of [[1, 2], [3, 4]]: [[1, 3], [2, 4]] @ [1, 1] = [4, 6];
    // then a scalar 0.5 times x: + [0.5, 0.5].
    let spec = program(
        vec![
            base(&[0.0, 0.0]),
            ro(&[1.0, 2.0, 3.0, 4.0]),
            base(&[1.0, 1.0]),
            ro(&[0.5]),
        ],
        vec![
            OpSpec::DotInc {
                a: ViewSpec {
                    base: 3,
                    offset: 0,
                    shape: vec![2, 2],
                    strides: vec![1, 2],
                },
                x: ViewSpec::range(4, 0, 2),
                y: ViewSpec::range(2, 0, 2),
            },
            OpSpec::DotInc {
                a: ViewSpec::scalar(5, 0),
                x: ViewSpec::range(4, 0, 2),
                y: ViewSpec::range(2, 0, 2),
            },
        ],
        vec![],
    );
    let p = run(spec, 1);
    assert_eq!(p.base(2).unwrap(), &[4.5, 6.5]);
}

/// A block-sparse program: `blocks` blocks of `rows x cols` (values from a
/// sine) in block rows given by `indptr`, block columns `indices`; y starts
/// at 1 and is incremented every step.
fn bsr_program(rows: usize, cols: usize, indices: &[usize], indptr: &[usize]) -> ProgramSpec {
    let blocks = indices.len();
    let a: Vec<f64> = (0..blocks * rows * cols)
        .map(|k| (k as f64 * 0.61 + 0.3).sin())
        .collect();
    let bc = indices.iter().max().map_or(0, |m| m + 1);
    let x: Vec<f64> = (0..bc * cols).map(|k| 1.5 - k as f64 * 0.25).collect();
    let ny = (indptr.len() - 1) * rows;
    program(
        vec![ro(&a), base(&x), base(&vec![1.0; ny])],
        vec![OpSpec::BsrDotInc {
            a: ViewSpec::dense(2, 0, &[blocks, rows, cols]),
            x: ViewSpec::range(3, 0, x.len()),
            y: ViewSpec::range(4, 0, ny),
            indices: indices.to_vec(),
            indptr: indptr.to_vec(),
        }],
        vec![ProbeSpec {
            view: ViewSpec::range(4, 0, ny),
            period: 1.0,
        }],
    )
}

/// The dense matrix of a block-sparse one, row-major.
fn bsr_dense(
    a: &[f64],
    [rows, cols]: [usize; 2],
    indices: &[usize],
    indptr: &[usize],
) -> (Vec<f64>, usize) {
    let bc = indices.iter().max().map_or(0, |m| m + 1);
    let (nr, nc) = ((indptr.len() - 1) * rows, bc * cols);
    let mut m = vec![0.0; nr * nc];
    for (i, w) in indptr.windows(2).enumerate() {
        for k in w[0]..w[1] {
            for r in 0..rows {
                for c in 0..cols {
                    // Blocks in one place add up (SciPy keeps duplicates and sums them).
                    m[(i * rows + r) * nc + indices[k] * cols + c] += a[(k * rows + r) * cols + c];
                }
            }
        }
    }
    (m, nc)
}

#[test]
fn bsr_dot_inc_is_the_dense_product() {
    // Block row 0: blocks in columns 2 and 0; block row 1: none; block
    // row 2: column 2 twice (duplicates sum) and column 1.
    // Also one block a block row or none (the optimizer's block diagonals).
    for (rows, cols, indices, indptr) in
        [(2, 3), (3, 1), (1, 9), (1, 1)]
            .into_iter()
            .flat_map(|(r, c)| {
                [
                    (r, c, &[2, 0, 2, 1, 2][..], &[0, 2, 2, 5][..]),
                    (r, c, &[1, 2, 0][..], &[0, 1, 1, 2, 3][..]),
                ]
            })
    {
        let spec = bsr_program(rows, cols, indices, indptr);
        let (a, x) = (spec.bases[2].init.clone(), spec.bases[3].init.clone());
        let (m, nc) = bsr_dense(&a, [rows, cols], indices, indptr);
        let p = run(spec, 2);
        for (r, got) in p.base(4).unwrap().iter().enumerate() {
            let want = 1.0 + 2.0 * (0..nc).map(|c| m[r * nc + c] * x[c]).sum::<f64>();
            assert!(
                (got - want).abs() < 1e-12,
                "{rows}x{cols} blocks, row {r}: {got} vs {want}"
            );
        }
        // The empty block row keeps its value.
        assert_eq!(p.base(4).unwrap()[rows..2 * rows], vec![1.0; rows][..]);
    }
}

#[test]
fn copy_with_slices_index_arrays_and_repeats() {
    // dst[[0, 0, -1]] += src[1:4] = [2, 3, 4]: dst[0] += 2 + 3, dst[2] += 4
    // (np.add.at semantics); then a plain set of a strided view.
    let spec = program(
        vec![
            base(&[1.0, 2.0, 3.0, 4.0]),
            base(&[0.0, 0.0, 0.0]),
            base(&[0.0, 0.0]),
        ],
        vec![
            OpSpec::Copy {
                src: ViewSpec::range(2, 1, 3),
                dst: ViewSpec::range(3, 0, 3),
                src_index: None,
                dst_index: Some(vec![0, 0, -1]),
                inc: true,
            },
            OpSpec::Copy {
                src: ViewSpec {
                    base: 2,
                    offset: 0,
                    shape: vec![2],
                    strides: vec![2],
                },
                dst: ViewSpec::range(4, 0, 2),
                src_index: None,
                dst_index: None,
                inc: false,
            },
        ],
        vec![],
    );
    let p = run(spec, 1);
    assert_eq!(p.base(3).unwrap(), &[5.0, 0.0, 4.0]);
    assert_eq!(p.base(4).unwrap(), &[1.0, 3.0]);
}

#[test]
fn copy_src_index_selects_and_repeated_set_is_refused() {
    let spec = program(
        vec![base(&[1.0, 2.0, 3.0]), base(&[0.0, 0.0])],
        vec![OpSpec::Copy {
            src: ViewSpec::range(2, 0, 3),
            dst: ViewSpec::range(3, 0, 2),
            src_index: Some(vec![2, 0]),
            dst_index: None,
            inc: false,
        }],
        vec![],
    );
    assert_eq!(run(spec, 1).base(3).unwrap(), &[3.0, 1.0]);
    let spec = program(
        vec![base(&[1.0, 2.0]), base(&[0.0, 0.0])],
        vec![OpSpec::Copy {
            src: ViewSpec::range(2, 0, 2),
            dst: ViewSpec::range(3, 0, 2),
            src_index: None,
            dst_index: Some(vec![1, 1]),
            inc: false,
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("repeated destination indices"));
}

#[test]
fn elementwise_inc_broadcasts_as_nengo() {
    // Y (2, 3) += A (2, 1) * X (3,): rows scaled by 1 and 2; then Y2 (3,) += 2 * X.
    let spec = program(
        vec![
            base(&[0.0; 6]),
            ro(&[1.0, 2.0]),
            ro(&[1.0, 2.0, 3.0]),
            base(&[10.0, 10.0, 10.0]),
            ro(&[2.0]),
        ],
        vec![
            OpSpec::ElementwiseInc {
                a: ViewSpec::dense(3, 0, &[2, 1]),
                x: ViewSpec::range(4, 0, 3),
                y: ViewSpec::dense(2, 0, &[2, 3]),
            },
            OpSpec::ElementwiseInc {
                a: ViewSpec::scalar(6, 0),
                x: ViewSpec::range(4, 0, 3),
                y: ViewSpec::range(5, 0, 3),
            },
        ],
        vec![],
    );
    let p = run(spec, 1);
    assert_eq!(p.base(2).unwrap(), &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0]);
    assert_eq!(p.base(5).unwrap(), &[12.0, 14.0, 16.0]);
}

#[test]
fn elementwise_inc_refuses_incompatible_shapes() {
    let spec = program(
        vec![base(&[0.0; 3]), ro(&[1.0, 2.0]), ro(&[1.0, 2.0, 3.0])],
        vec![OpSpec::ElementwiseInc {
            a: ViewSpec::range(3, 0, 2),
            x: ViewSpec::range(4, 0, 3),
            y: ViewSpec::range(2, 0, 3),
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("incompatible shapes"));
}

fn lif_program(j: f64, v0: f64) -> ProgramSpec {
    // Bases: 2 J, 3 output, 4 voltage, 5 refractory_time.
    program(
        vec![base(&[j]), base(&[0.0]), base(&[v0]), base(&[0.0])],
        vec![OpSpec::Neurons {
            kind: NeuronKind::Lif {
                tau_rc: 0.02,
                tau_ref: 0.002,
                min_voltage: 0.0,
                amplitude: 1.0,
            },
            j: ViewSpec::range(2, 0, 1),
            output: ViewSpec::range(3, 0, 1),
            voltage: Some(ViewSpec::range(4, 0, 1)),
            refractory: Some(ViewSpec::range(5, 0, 1)),
        }],
        vec![ProbeSpec {
            view: ViewSpec::range(3, 0, 1),
            period: 1.0,
        }],
    )
}

#[test]
fn lif_first_step_is_the_discretised_lowpass_of_nengo() {
    // v = 0 - (2 - 0) expm1(-0.001 / 0.02) = 2 (1 - e^-0.05).
    let p = run(lif_program(2.0, 0.0), 1);
    assert_eq!(p.base(4).unwrap(), &[0.09754115099857198]);
    assert_eq!(p.base(3).unwrap(), &[0.0]);
    assert_eq!(p.base(5).unwrap(), &[-DT]);
}

#[test]
fn lif_spike_sets_refractory_time_from_the_spike_time() {
    // v0 = 0.99, J = 2: v = 0.99 - 1.01 expm1(-0.05) > 1, a spike of 1/dt;
    // t_spike = dt + tau_rc log1p(-(v - 1) / (J - 1)), refractory = tau_ref + t_spike.
    let p = run(lif_program(2.0, 0.99), 1);
    let v = 0.99 - (2.0 - 0.99) * (-0.05f64).exp_m1();
    let t_spike = DT + 0.02 * (-(v - 1.0) / (2.0 - 1.0)).ln_1p();
    assert_eq!(p.base(3).unwrap(), &[1000.0]);
    assert_eq!(p.base(4).unwrap(), &[0.0]);
    assert_eq!(p.base(5).unwrap(), &[0.002 + t_spike]);
    assert!(t_spike > 0.0 && t_spike < DT);
}

#[test]
fn lif_fires_63_spikes_in_one_second_at_j2() {
    // Nengo 4.1: LIF rate at J = 2 is 1 / (tau_ref + tau_rc ln 2) = 63.04 Hz;
    // from v = 0 a second holds 63 spikes (crates/snn/src/neurons/stepper.rs pins the same).
    let p = run(lif_program(2.0, 0.0), 1000);
    let spikes: f64 = p.probe_data(0).unwrap().iter().sum::<f64>() * DT;
    assert_eq!(spikes, 63.0);
}

#[test]
fn lif_rate_relu_and_spiking_relu_outputs() {
    let spec = program(
        vec![
            base(&[2.0, 0.5]),
            base(&[0.0, 0.0]),
            base(&[-1.0, 3.0]),
            base(&[0.0, 0.0]),
            base(&[0.5, 0.5]),
            base(&[0.0, 0.0]),
            base(&[0.9995, 0.0]),
        ],
        vec![
            OpSpec::Neurons {
                kind: NeuronKind::LifRate {
                    tau_rc: 0.02,
                    tau_ref: 0.002,
                    amplitude: 1.0,
                },
                j: ViewSpec::range(2, 0, 2),
                output: ViewSpec::range(3, 0, 2),
                voltage: None,
                refractory: None,
            },
            OpSpec::Neurons {
                kind: NeuronKind::RectifiedLinear { amplitude: 2.0 },
                j: ViewSpec::range(4, 0, 2),
                output: ViewSpec::range(5, 0, 2),
                voltage: None,
                refractory: None,
            },
            OpSpec::Neurons {
                kind: NeuronKind::SpikingRectifiedLinear { amplitude: 1.0 },
                j: ViewSpec::range(6, 0, 2),
                output: ViewSpec::range(7, 0, 2),
                voltage: Some(ViewSpec::range(8, 0, 2)),
                refractory: None,
            },
        ],
        vec![],
    );
    let p = run(spec, 1);
    // LIFRate: 1 / (0.002 + 0.02 log1p(1 / (2 - 1))) and 0 below threshold.
    assert_eq!(p.base(3).unwrap(), &[63.04000219064139, 0.0]);
    assert_eq!(p.base(5).unwrap(), &[0.0, 6.0]);
    // v = 0.9995 + 0.5 * 0.001 = 1.0: one spike (1/dt), v back to 0.
    assert_eq!(p.base(7).unwrap(), &[1000.0, 0.0]);
    assert_eq!(p.base(8).unwrap(), &[0.0, 0.0005]);
}

#[test]
fn neuron_nan_current_is_a_typed_error() {
    // J = inf * 0 = NaN, made by an ElementwiseInc before the neurons (op 2).
    let mut spec = lif_program(0.0, 0.0);
    spec.bases.push(ro(&[f64::INFINITY]));
    spec.bases.push(ro(&[0.0]));
    spec.ops.insert(
        1,
        OpSpec::ElementwiseInc {
            a: ViewSpec::range(6, 0, 1),
            x: ViewSpec::range(7, 0, 1),
            y: ViewSpec::range(2, 0, 1),
        },
    );
    let mut p = Program::new(spec).unwrap();
    let e = p.run_steps(1, no_host).unwrap_err();
    assert_eq!(
        e,
        SnnError::NonFiniteState {
            what: "neuron input current",
            op: 2,
            step: 1
        }
    );
}

#[test]
fn nan_initial_values_are_refused() {
    let spec = program(vec![base(&[f64::NAN])], vec![], vec![]);
    assert!(bad_problem(spec).contains("initial value contains NaN"));
}

fn filter_program(
    filter: FilterKind,
    nx: usize,
    x0: &[f64],
    u: f64,
    mode: WriteMode,
) -> ProgramSpec {
    let mut x = x0.to_vec();
    x.resize(nx, 0.0);
    program(
        vec![base(&[u]), base(&[0.25]), base(&x)],
        vec![OpSpec::LinearFilter {
            input: ViewSpec::range(2, 0, 1),
            output: ViewSpec::range(3, 0, 1),
            state: ViewSpec::dense(4, 0, &[nx, 1]),
            filter,
            mode,
        }],
        vec![ProbeSpec {
            view: ViewSpec::range(3, 0, 1),
            period: 1.0,
        }],
    )
}

#[test]
fn lowpass_one_x_steps_a_unit_input() {
    // Lowpass(0.005) at dt = 0.001, zoh: a = exp(-0.2), b = 1 - a.
    let (a, b) = (0.8187307530779818, 0.18126924692201815);
    let p = run(
        filter_program(FilterKind::OneX { a, b }, 1, &[0.0], 1.0, WriteMode::Set),
        2,
    );
    assert_eq!(
        p.probe_data(0).unwrap(),
        &[0.18126924692201815, 0.3296799539643607]
    );
}

#[test]
fn inc_mode_adds_and_no_x_scales() {
    let p = run(
        filter_program(FilterKind::NoX { d: 3.0 }, 0, &[], 2.0, WriteMode::Inc),
        2,
    );
    // Output starts at 0.25 and gains 3 * 2 each step.
    assert_eq!(p.probe_data(0).unwrap(), &[6.25, 12.25]);
}

#[test]
fn general_filter_outputs_before_updating_the_state() {
    // A = [[0.5, 0.1], [0, 0.25]], B = [1, 2], C = [1, -1], D = 0.5, u = 2, x0 = [1, 1]:
    // y1 = C x0 + D u = 1; x1 = A x0 + B u = [2.6, 4.25]; y2 = C x1 + 1 = -0.65.
    let filter = FilterKind::General {
        a: vec![0.5, 0.1, 0.0, 0.25],
        b: vec![1.0, 2.0],
        c: vec![1.0, -1.0],
        d: 0.5,
    };
    let p = run(
        filter_program(filter, 2, &[1.0, 1.0], 2.0, WriteMode::Set),
        2,
    );
    assert_eq!(p.probe_data(0).unwrap(), &[1.0, -0.6499999999999999]);
    let nod = FilterKind::NoD {
        a: vec![0.5, 0.1, 0.0, 0.25],
        b: vec![1.0, 2.0],
        c: vec![1.0, -1.0],
    };
    // NoD: x1 = [2.6, 4.25] first, then y1 = C x1 = -1.65.
    let p = run(filter_program(nod, 2, &[1.0, 1.0], 2.0, WriteMode::Set), 1);
    assert_eq!(p.probe_data(0).unwrap(), &[2.6 - 4.25]);
    assert_eq!(p.base(4).unwrap(), &[2.6, 4.25]);
}

#[test]
fn probes_sample_when_the_step_modulo_the_period_is_below_one() {
    // Nengo's `n_steps % period < 1`: period 2.5 samples after steps 3, 5, 8, 10.
    let spec = program(
        vec![],
        vec![],
        vec![ProbeSpec {
            view: ViewSpec::scalar(0, 0),
            period: 2.5,
        }],
    );
    let mut p = run(spec, 10);
    assert_eq!(p.probe_data(0).unwrap(), &[3.0, 5.0, 8.0, 10.0]);
    assert_eq!(p.take_probe_data(0).unwrap(), vec![3.0, 5.0, 8.0, 10.0]);
    assert!(p.probe_data(0).unwrap().is_empty());
    p.reset();
    assert_eq!(p.n_steps(), 0.0);
}

#[test]
fn host_ops_see_inputs_and_write_outputs_in_order() {
    // Host 7 doubles base 2 into base 3; the Copy after it sees the new value.
    let spec = program(
        vec![base(&[1.5]), base(&[0.0]), base(&[0.0])],
        vec![
            OpSpec::Host {
                id: 7,
                inputs: vec![ViewSpec::range(2, 0, 1), ViewSpec::scalar(1, 0)],
                outputs: vec![ViewSpec::range(3, 0, 1)],
            },
            OpSpec::Copy {
                src: ViewSpec::range(3, 0, 1),
                dst: ViewSpec::range(4, 0, 1),
                src_index: None,
                dst_index: None,
                inc: true,
            },
        ],
        vec![],
    );
    let mut p = Program::new(spec).unwrap();
    assert_eq!(p.host_ops(), 1);
    let mut seen_t = Vec::new();
    p.run_steps(2, |id, io| {
        assert_eq!(id, 7);
        seen_t.push(io.inputs[1][0]);
        io.outputs[0].push(2.0 * io.inputs[0][0]);
        Ok(())
    })
    .unwrap();
    assert_eq!(seen_t, vec![DT, 2.0 * DT]);
    assert_eq!(p.base(4).unwrap(), &[6.0]);
    let e = p.run_steps(1, |_, _| Err(SnnError::HostFailed { op: 1 }));
    assert_eq!(e, Err(SnnError::HostFailed { op: 1 }));
    let e = p.run_steps(1, |_, _| Ok(())).unwrap_err();
    assert!(
        matches!(e, SnnError::BadProgram { ref problem, .. } if problem.contains("returned 0 values"))
    );
}

#[test]
fn malformed_programs_are_typed_errors() {
    // A view past the end of its base.
    let spec = program(
        vec![base(&[0.0; 3])],
        vec![OpSpec::Reset {
            dst: ViewSpec::range(2, 1, 3),
            value: 0.0,
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("reaches element 3 of a base of 3"));
    // A missing base.
    let spec = program(
        vec![],
        vec![OpSpec::Reset {
            dst: ViewSpec::range(9, 0, 1),
            value: 0.0,
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("base 9 does not exist"));
    // A DotInc whose matrix does not fit the vector.
    let spec = program(
        vec![base(&[0.0; 2]), ro(&[1.0; 6]), base(&[1.0; 2])],
        vec![OpSpec::DotInc {
            a: ViewSpec::dense(3, 0, &[2, 3]),
            x: ViewSpec::range(4, 0, 2),
            y: ViewSpec::range(2, 0, 2),
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("X (columns of A): expected 3 elements, got 2"));
    // Block-sparse products: indptr not from 0 to the blocks, or falling;
    // an index per block; x and y sized by the block columns and rows.
    let bsr = |indices: Vec<usize>, indptr: Vec<usize>, nx: usize, shape: Vec<usize>| {
        let mut spec = bsr_program(2, 3, &[1, 0], &[0, 1, 2]);
        spec.bases[3].init = vec![0.0; nx];
        if let OpSpec::BsrDotInc {
            a,
            x,
            indices: i,
            indptr: p,
            ..
        } = &mut spec.ops[1]
        {
            (*i, *p) = (indices, indptr);
            x.shape = vec![nx];
            *a = ViewSpec::dense(2, 0, &shape);
        }
        bad_problem(spec)
    };
    assert!(
        bsr(vec![1, 0], vec![0, 1, 3], 6, vec![2, 2, 3])
            .contains("indptr [0, 1, 3] must rise from 0 to the number of blocks (2)")
    );
    assert!(bsr(vec![1, 0], vec![0, 2, 1, 2], 6, vec![2, 2, 3]).contains("must rise from 0"));
    assert!(
        bsr(vec![1], vec![0, 1, 2], 6, vec![2, 2, 3])
            .contains("indices (one per block): expected 2 elements, got 1")
    );
    assert!(
        bsr(vec![1, 0], vec![0, 1, 2], 5, vec![2, 2, 3])
            .contains("X (block columns x cols): expected 6 elements, got 5")
    );
    assert!(
        bsr(vec![1, 0], vec![0, 2], 6, vec![2, 2, 3])
            .contains("Y (block rows x rows): expected 2 elements, got 4")
    );
    assert!(
        bsr(vec![1, 0], vec![0, 1, 2], 6, vec![4, 3])
            .contains("A has shape [4, 3]; a block-sparse matrix needs (blocks, rows, cols)")
    );
    // A NaN neuron parameter.
    let mut spec = lif_program(1.0, 0.0);
    if let OpSpec::Neurons { kind, .. } = &mut spec.ops[1] {
        *kind = NeuronKind::Lif {
            tau_rc: f64::NAN,
            tau_ref: 0.002,
            min_voltage: 0.0,
            amplitude: 1.0,
        };
    }
    assert!(bad_problem(spec).contains("tau_rc must be finite"));
    // A write to a read-only base.
    let spec = program(
        vec![ro(&[1.0])],
        vec![OpSpec::Reset {
            dst: ViewSpec::range(2, 0, 1),
            value: 0.0,
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("read-only base 2"));
    // An index past the rows; a bad probe period; a bad dt.
    let spec = program(
        vec![base(&[1.0, 2.0]), base(&[0.0])],
        vec![OpSpec::Copy {
            src: ViewSpec::range(2, 0, 2),
            dst: ViewSpec::range(3, 0, 1),
            src_index: Some(vec![2]),
            dst_index: None,
            inc: false,
        }],
        vec![],
    );
    assert!(bad_problem(spec).contains("src index 2 is out of range for 2 rows"));
    let spec = program(
        vec![],
        vec![],
        vec![ProbeSpec {
            view: ViewSpec::scalar(0, 0),
            period: 0.0,
        }],
    );
    assert!(bad_problem(spec).contains("period must be finite and > 0"));
    let mut spec = program(vec![], vec![], vec![]);
    spec.dt = -1.0;
    assert!(bad_problem(spec).contains("dt must be finite and >= 0"));
    let mut spec = program(vec![], vec![], vec![]);
    spec.dt = f64::NAN;
    assert!(bad_problem(spec).contains("dt must be finite and >= 0"));
    // Nengo's own test_signal_init_values builds a Model with dt = 0.
    let mut spec = program(vec![], vec![], vec![]);
    spec.dt = 0.0;
    assert!(Program::new(spec).is_ok());
}

#[test]
fn populations_are_split_in_parts_of_about_1024_neurons_on_threads() {
    assert_eq!(kernels::parts(2047, 8), 1);
    assert_eq!(kernels::parts(2048, 2), 2);
    assert_eq!(kernels::parts(100_000, 1), 1);
    assert_eq!(kernels::parts(10_003, 2), 9);
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Every base's values, as bits.
fn base_bits(p: &Program) -> Vec<Vec<u64>> {
    (0..p.n_bases()).map(|b| bits(p.base(b).unwrap())).collect()
}

/// `spec` run for `steps` steps on `threads` threads.
fn run_on_threads(spec: &ProgramSpec, threads: usize, steps: u64) -> Program {
    let mut p = Program::new(spec.clone()).expect("valid program");
    p.set_threads(threads).expect("threads >= 1");
    assert_eq!(p.threads(), threads);
    p.run_steps(steps, no_host).expect("runs");
    p
}

#[test]
fn a_population_on_several_threads_is_the_same_bits() {
    // 10,003 neurons (nine parts on more than one thread, the last one short
    // and not a multiple of 8, dealt out to 2, 3 or 4 threads): in place and
    // gathered.
    let (spec, _) = lif_population(10_003, -0.5, 0.02);
    for spec in [spec.clone(), packed(&spec)] {
        let mut runs = Vec::new();
        for threads in 1..=4 {
            let p = run_on_threads(&spec, threads, 60);
            runs.push((base_bits(&p), bits(p.probe_data(0).unwrap())));
        }
        assert!(runs[0].1.iter().filter(|&&s| s != 0).count() > 10_000);
        for run in &runs[1..] {
            assert!(run == &runs[0]);
        }
    }
}

/// Values from a sine, so no two rows are alike.
fn wave(n: usize, phase: f64) -> Vec<f64> {
    (0..n).map(|k| (k as f64 * 0.37 + phase).sin()).collect()
}

#[test]
fn large_row_ops_on_several_threads_are_the_same_bits() {
    // Copies, matrix-vector products and block-sparse products of 2,000 to
    // 3,001 rows (split over the threads; none a multiple of 8 rows but
    // 2,800), each into a base of its own (in place) and through an index
    // array (gathered, on the caller).
    let n = 3001;
    let bases = vec![
        ro(&wave(n, 0.1)),           // 2: a vector
        ro(&[0.75]),                 // 3: a scalar
        ro(&wave(2500 * 3, 0.2)),    // 4: a 2500 x 3 matrix
        ro(&wave(3, 0.3)),           // 5: its x
        ro(&wave(4 * 700 * 2, 0.4)), // 6: four 700 x 2 blocks
        ro(&wave(3 * 2, 0.5)),       // 7: their x (3 block columns)
        base(&wave(n, 0.6)),         // 8..: the outputs
        base(&wave(n, 0.7)),
        base(&wave(2500, 0.8)),
        base(&wave(2500, 0.9)),
        base(&wave(n, 1.0)),
        base(&wave(2500, 1.1)),
        base(&wave(2600, 1.2)),
        base(&wave(2600, 1.3)),
        base(&wave(2800, 1.4)),
        base(&wave(2000, 1.5)),
    ];
    let copy = |src: ViewSpec, dst: usize, len: usize, inc: bool| OpSpec::Copy {
        src,
        dst: ViewSpec::range(dst, 0, len),
        src_index: None,
        dst_index: None,
        inc,
    };
    let ops = vec![
        copy(ViewSpec::range(2, 0, n), 8, n, false),
        copy(ViewSpec::range(2, 0, n), 9, n, true),
        copy(ViewSpec::scalar(3, 0), 10, 2500, false),
        copy(ViewSpec::scalar(3, 0), 11, 2500, true),
        OpSpec::DotInc {
            a: ViewSpec::dense(2, 0, &[n, 1]),
            x: ViewSpec::range(3, 0, 1),
            y: ViewSpec::range(12, 0, n),
        },
        OpSpec::DotInc {
            a: ViewSpec::dense(4, 0, &[2500, 3]),
            x: ViewSpec::range(5, 0, 3),
            y: ViewSpec::range(13, 0, 2500),
        },
        OpSpec::DotInc {
            a: ViewSpec::scalar(3, 0),
            x: ViewSpec::range(2, 0, 2600),
            y: ViewSpec::range(14, 0, 2600),
        },
        OpSpec::DotInc {
            a: ViewSpec::range(2, 0, 2600),
            x: ViewSpec::scalar(3, 0),
            y: ViewSpec::range(15, 0, 2600),
        },
        // One block a block row (split), then two in the first block row
        // (on the caller), 2,000 rows of 500.
        OpSpec::BsrDotInc {
            a: ViewSpec::dense(6, 0, &[4, 700, 2]),
            x: ViewSpec::range(7, 0, 6),
            y: ViewSpec::range(16, 0, 2800),
            indices: vec![2, 0, 1, 2],
            indptr: vec![0, 1, 2, 3, 4],
        },
        OpSpec::BsrDotInc {
            a: ViewSpec::dense(6, 0, &[4, 500, 2]),
            x: ViewSpec::range(7, 0, 6),
            y: ViewSpec::range(17, 0, 2000),
            indices: vec![2, 0, 1, 2],
            indptr: vec![0, 2, 2, 3, 4],
        },
    ];
    let spec = program(bases, ops, vec![]);
    for spec in [spec.clone(), packed(&spec)] {
        let runs: Vec<_> = (1..=4)
            .map(|threads| base_bits(&run_on_threads(&spec, threads, 3)))
            .collect();
        for (t, run) in runs.iter().enumerate().skip(1) {
            for (b, (got, want)) in run.iter().zip(&runs[0]).enumerate() {
                assert!(got == want, "base {b} on {} threads differs", t + 1);
            }
        }
    }
}

#[test]
fn long_dots_on_several_threads_are_the_same_bits_and_the_sum() {
    // Decoder-like products: few rows of thousands of columns (not a
    // multiple of the 1,024-column blocks nor of 16), whose blocks are
    // spread over the threads; a block row with no block adds zero.
    let (cols, bcols) = (5001, 4100);
    let (a, x) = (wave(2 * cols, 0.1), wave(cols, 0.2));
    let (blocks, bx) = (wave(3 * bcols, 0.3), wave(3 * bcols, 0.4));
    let (y0, mut y1) = (wave(2, 0.5), wave(4, 0.6));
    // The empty block row's y: -0 + 0 is +0, as SciPy's product of a
    // zeroed vector added to y.
    y1[1] = -0.0;
    let spec = program(
        vec![ro(&a), ro(&x), ro(&blocks), ro(&bx), base(&y0), base(&y1)],
        vec![
            OpSpec::DotInc {
                a: ViewSpec::dense(2, 0, &[2, cols]),
                x: ViewSpec::range(3, 0, cols),
                y: ViewSpec::range(6, 0, 2),
            },
            OpSpec::BsrDotInc {
                a: ViewSpec::dense(4, 0, &[3, 1, bcols]),
                x: ViewSpec::range(5, 0, 3 * bcols),
                y: ViewSpec::range(7, 0, 4),
                indices: vec![2, 0, 1],
                indptr: vec![0, 1, 1, 2, 3],
            },
        ],
        vec![],
    );
    let naive = |a: &[f64], x: &[f64]| a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
    let row = |k: usize| &blocks[k * bcols..(k + 1) * bcols];
    let bxs = |c: usize| &bx[c * bcols..(c + 1) * bcols];
    let want0 = [y0[0] + naive(&a[..cols], &x), y0[1] + naive(&a[cols..], &x)];
    let want1 = [
        y1[0] + naive(row(0), bxs(2)),
        y1[1],
        y1[2] + naive(row(1), bxs(0)),
        y1[3] + naive(row(2), bxs(1)),
    ];
    // The outputs: bases 6 and 7, or in the packed base after the inputs.
    let at = a.len() + x.len() + blocks.len() + bx.len();
    let outputs = |p: &Program, gathered: bool| -> (Vec<f64>, Vec<f64>) {
        if gathered {
            let b = p.base(2).unwrap();
            (b[at..at + 2].to_vec(), b[at + 2..at + 6].to_vec())
        } else {
            (p.base(6).unwrap().to_vec(), p.base(7).unwrap().to_vec())
        }
    };
    let mut runs = Vec::new();
    for (gathered, spec) in [(false, spec.clone()), (true, packed(&spec))] {
        for threads in 1..=4 {
            let p = run_on_threads(&spec, threads, 1);
            let (got0, got1) = outputs(&p, gathered);
            let (got0, got1) = (&got0[..], &got1[..]);
            for (got, want) in got0.iter().chain(got1).zip(want0.iter().chain(&want1)) {
                let tol = 1e-12 * want.abs().max(1.0);
                assert!(
                    (got - want).abs() < tol,
                    "{got} != {want} on {threads} threads"
                );
            }
            assert_eq!(got1[1].to_bits(), 0.0f64.to_bits(), "the empty block row");
            runs.push((bits(got0), bits(got1)));
        }
    }
    for (k, run) in runs.iter().enumerate() {
        assert!(run == &runs[0], "run {k} (gathered: {}) differs", k >= 4);
    }
}

#[test]
fn a_nan_current_in_a_split_population_is_a_typed_error() {
    // One NaN among 5,000 neurons (in the fourth of four parts), on 1 and 2
    // threads.
    for threads in [1, 2] {
        let (spec, mut j) = lif_population(5000, 0.0, 0.02);
        let mut p = Program::new(spec).expect("valid program");
        p.set_threads(threads).expect("threads >= 1");
        j[4000] = f64::NAN;
        p.set_base(2, &j).expect("same length");
        assert_eq!(
            p.run_steps(1, no_host).unwrap_err(),
            SnnError::NonFiniteState {
                what: "neuron input current",
                op: 1,
                step: 1
            }
        );
    }
}

#[test]
fn probe_samples_grow_and_keep_their_values() {
    // From no room (each step's room doubles it), then room made ahead.
    let mut s = Samples::default();
    for k in 0..5 {
        s.next(3).copy_from_slice(&[k as f64; 3]);
    }
    s.room(2);
    s.next(2).copy_from_slice(&[9.0, 9.0]);
    let want: Vec<f64> = (0..5)
        .flat_map(|k| [k as f64; 3])
        .chain([9.0, 9.0])
        .collect();
    assert_eq!(s.take(), want);
    assert!(s.take().is_empty());
    s.next(1)[0] = 7.0;
    assert_eq!(s.take(), [7.0]);
    // A thousand short runs (room for one sample each, as `run_steps(1)`
    // makes) grow the buffer a few times, not a thousand.
    let mut grown = 0;
    for k in 0..1000 {
        let before = s.buf.len();
        s.room(3);
        grown += usize::from(s.buf.len() != before);
        s.next(3).fill(k as f64);
    }
    assert!(grown <= 12, "{grown} copies");
    assert_eq!(s.take().len(), 3000);
}

#[test]
fn a_probe_buffer_given_back_holds_the_next_run_of_its_length() {
    // A run of 100 steps leaves its room of one sample more as the taken
    // vector's spare capacity; given back, it holds the next run of 100
    // steps in place (the same memory), the old values overwritten.
    let mut p = Program::new(lif_program(2.0, 0.0)).expect("valid program");
    p.run_steps(100, no_host).unwrap();
    let first = p.take_probe_data(0).unwrap();
    assert_eq!(first.len(), 100);
    assert!(first.capacity() > 100, "the room is kept");
    assert!(first.iter().any(|&s| s > 0.0), "the neuron spikes");
    let (want, at) = (first.clone(), first.as_ptr());
    p.reset();
    p.give_back_probe_buffer(0, first).unwrap();
    p.run_steps(100, no_host).unwrap();
    assert_eq!(p.probe_data(0).unwrap(), &want[..]);
    assert_eq!(p.probe_data(0).unwrap().as_ptr(), at);
    // Not taken while the probe has samples; an unknown probe is an error.
    p.give_back_probe_buffer(0, vec![1.0; 1000]).unwrap();
    assert_eq!(p.take_probe_data(0).unwrap(), want);
    assert!(p.give_back_probe_buffer(1, Vec::new()).is_err());
}

#[test]
fn a_taken_probe_keeps_room_up_to_its_size_and_drops_more() {
    // A host op writes 3 values a step into a probed signal and fails at
    // step `fail` of a run of `steps` (the failing step records nothing).
    // The run's room, `(steps + 1) * 3`, stays the taken vector's capacity
    // while it is at most twice the samples, and is dropped beyond.
    let spec = program(
        vec![base(&[0.0; 3])],
        vec![OpSpec::Host {
            id: 0,
            inputs: vec![],
            outputs: vec![ViewSpec::range(2, 0, 3)],
        }],
        vec![ProbeSpec {
            view: ViewSpec::range(2, 0, 3),
            period: 1.0,
        }],
    );
    let taken = |steps: u64, fail: u64| {
        let mut p = Program::new(spec.clone()).unwrap();
        let mut k = 0;
        let r = p.run_steps(steps, |_, io| {
            k += 1;
            if k == fail {
                return Err(SnnError::HostFailed { op: 0 });
            }
            io.outputs[0].extend([k as f64; 3]);
            Ok(())
        });
        assert_eq!(r.is_err(), fail <= steps);
        let v = p.take_probe_data(0).unwrap();
        assert_eq!(v.len() as u64, 3 * (fail.min(steps + 1) - 1));
        assert_eq!(v[v.len() - 1], (fail.min(steps + 1) - 1) as f64);
        v.capacity()
    };
    assert_eq!(
        taken(100, 1000),
        303,
        "a whole run: the room of one sample more"
    );
    assert_eq!(taken(19, 11), 60, "room of twice the samples, kept");
    assert!(
        taken(100, 11) < 60,
        "room of ten times the samples, dropped"
    );
}

#[test]
fn populations_stepped_for_the_baseline_cpu_are_the_same_bits() {
    // The run-time pick (AVX2 on most x86-64 machines) against the code
    // built for the baseline CPU, with the second pass's small-argument
    // functions (tau_rc 0.02) and libm's (tau_rc 0.01, dt / tau_rc > SMALL).
    for tau_rc in [0.02, 0.01] {
        let (spec, _) = lif_population(1003, -0.5, tau_rc);
        let mut runs = Vec::new();
        for baseline in [false, true] {
            kernels::BASELINE.store(baseline, std::sync::atomic::Ordering::Relaxed);
            let p = run(spec.clone(), 200);
            runs.push((base_bits(&p), p.probe_data(0).unwrap().to_vec()));
        }
        kernels::BASELINE.store(false, std::sync::atomic::Ordering::Relaxed);
        assert!(runs[0].1.iter().filter(|&&s| s > 0.0).count() > 5000);
        assert!(runs[0] == runs[1], "tau_rc {tau_rc}");
    }
}

#[test]
fn voltages_set_above_one_take_libms_log1p_in_the_small_path() {
    // tau_rc 0.02 (the small-argument path), J = 2. Voltages set above 1
    // from outside spike with an overshoot (v - 1) / (J - 1) > SMALL, which
    // log1p_small does not cover: those lanes must be Nengo's step exactly.
    // They are mixed in groups of four with a spike the small path takes
    // (0.99), a neuron that does not spike (0.2) and one not marked (0.0).
    let n = 203;
    let (spec, _) = lif_population(n, 0.0, 0.02);
    let mut p = Program::new(spec).expect("valid program");
    let pattern = [1.5, 0.99, 0.2, 1.7, 0.0, 3.0, 0.99];
    let v0: Vec<f64> = (0..n).map(|i| pattern[i % pattern.len()]).collect();
    p.set_base(2, &vec![2.0; n]).expect("same length");
    p.set_base(4, &v0).expect("same length");
    p.run_steps(1, no_host).expect("runs");
    let (got_v, got_r) = (p.base(4).unwrap(), p.base(5).unwrap());
    for (i, &v_start) in v0.iter().enumerate() {
        let (mut v, mut r) = (v_start, 0.0);
        let spike = nengo_lif(2.0, &mut v, &mut r, 0.0, 0.02);
        assert_eq!(p.probe_data(0).unwrap()[i], spike, "neuron {i} spike");
        if v_start > 1.0 {
            assert_eq!(got_r[i].to_bits(), r.to_bits(), "neuron {i} refractory");
            assert_eq!(got_v[i].to_bits(), v.to_bits(), "neuron {i} voltage");
        } else {
            assert!(
                ulps(got_r[i], r) <= 8 && ulps(got_v[i], v) <= 8,
                "neuron {i}"
            );
        }
    }
}

#[test]
fn zero_threads_is_a_typed_error() {
    let (spec, _) = lif_population(8, 0.0, 0.02);
    let mut p = Program::new(spec).expect("valid program");
    assert!(matches!(
        p.set_threads(0),
        Err(SnnError::ZeroCount {
            what: "threads",
            ..
        })
    ));
    assert_eq!(p.threads(), 1);
}

#[test]
fn set_base_checks_the_length() {
    let mut p = Program::new(program(vec![base(&[0.0; 2])], vec![], vec![])).unwrap();
    p.set_base(2, &[1.0, 2.0]).unwrap();
    assert_eq!(p.base(2).unwrap(), &[1.0, 2.0]);
    assert!(matches!(
        p.set_base(2, &[1.0]),
        Err(SnnError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(matches!(p.base(5), Err(SnnError::UnknownId { .. })));
    p.reset();
    assert_eq!(p.base(2).unwrap(), &[0.0, 0.0]);
}

/// Nengo 4.1's `LIF.step` (nengo/neurons.py) for one neuron, written out
/// with no shortcut: `expm1` and `log1p` on every neuron that needs them.
fn nengo_lif(j: f64, v: &mut f64, r: &mut f64, min_voltage: f64, tau_rc: f64) -> f64 {
    let tau_ref = 0.002;
    *r -= DT;
    let delta = (DT - *r).clamp(0.0, DT);
    *v -= (j - *v) * (-delta / tau_rc).exp_m1();
    let spiked = *v > 1.0;
    if spiked {
        let t_spike = DT + tau_rc * (-(*v - 1.0) / (j - 1.0)).ln_1p();
        *r = tau_ref + t_spike;
    }
    if *v < min_voltage {
        *v = min_voltage;
    }
    if spiked {
        *v = 0.0;
    }
    if spiked { 1.0 / DT } else { 0.0 }
}

/// A LIF population of `n` neurons with currents spread over silent,
/// slow and fast firing (and a min_voltage below 0, so the floor acts).
fn lif_population(n: usize, min_voltage: f64, tau_rc: f64) -> (ProgramSpec, Vec<f64>) {
    let j: Vec<f64> = (0..n)
        .map(|i| -1.0 + 8.0 * ((i as f64 * 0.618_033_988_75) % 1.0))
        .collect();
    let spec = program(
        vec![
            base(&j),
            base(&vec![0.0; n]),
            base(&vec![0.0; n]),
            base(&vec![0.0; n]),
        ],
        vec![OpSpec::Neurons {
            kind: NeuronKind::Lif {
                tau_rc,
                tau_ref: 0.002,
                min_voltage,
                amplitude: 1.0,
            },
            j: ViewSpec::range(2, 0, n),
            output: ViewSpec::range(3, 0, n),
            voltage: Some(ViewSpec::range(4, 0, n)),
            refractory: Some(ViewSpec::range(5, 0, n)),
        }],
        vec![ProbeSpec {
            view: ViewSpec::range(3, 0, n),
            period: 1.0,
        }],
    );
    (spec, j)
}

/// Runs a 203-neuron population (not a multiple of 8, so the last word
/// of marks is partial) for 300 steps, and Nengo's step beside it.
fn lif_population_and_nengo(tau_rc: f64) -> (Program, [Vec<f64>; 3]) {
    let (n, steps, min_v) = (203, 300, -0.5);
    let (spec, j) = lif_population(n, min_v, tau_rc);
    let p = run(spec, steps);
    let (mut v, mut r) = (vec![0.0; n], vec![0.0; n]);
    let mut spikes = Vec::new();
    for _ in 0..steps {
        for i in 0..n {
            spikes.push(nengo_lif(j[i], &mut v[i], &mut r[i], min_v, tau_rc));
        }
    }
    // The run has every case: spikes, refractory periods ending within a
    // step, and neurons held at the floor.
    assert!(spikes.iter().filter(|&&s| s > 0.0).count() > 1000);
    assert!(v.contains(&min_v));
    (p, [v, r, spikes])
}

#[test]
fn lif_population_matches_nengos_step_bit_for_bit() {
    // dt / tau_rc = 0.1 > SMALL: the second pass calls libm as Nengo does.
    let (p, [v, r, spikes]) = lif_population_and_nengo(0.01);
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(p.base(4).unwrap()), bits(&v), "voltage");
    assert_eq!(bits(p.base(5).unwrap()), bits(&r), "refractory_time");
    assert_eq!(bits(p.probe_data(0).unwrap()), bits(&spikes), "spikes");
}

#[test]
fn lif_population_with_small_argument_functions_keeps_nengos_spikes() {
    // Nengo's default tau_rc = 0.02: dt / tau_rc = 0.05 <= SMALL, so spikes
    // and ends of refractory periods take expm1_small / log1p_small. The
    // spikes are Nengo's; voltages and refractory times within a few ulps.
    let (p, [v, r, spikes]) = lif_population_and_nengo(0.02);
    assert_eq!(p.probe_data(0).unwrap(), &spikes[..], "spikes");
    for (name, got, want) in [
        ("voltage", p.base(4).unwrap(), &v),
        ("refractory", p.base(5).unwrap(), &r),
    ] {
        let worst = got
            .iter()
            .zip(want)
            .map(|(a, b)| ulps(*a, *b))
            .max()
            .unwrap_or(0);
        assert!(worst <= 8, "{name}: {worst} ulps");
    }
    // Not the same bits everywhere: the small-argument path did run.
    assert_ne!(p.base(5).unwrap(), &r[..]);
}

/// The same program with every base after step and time packed into one
/// base: each op then reads and writes one base, so it runs through the
/// gather / scatter path instead of in place.
fn packed(spec: &ProgramSpec) -> ProgramSpec {
    let mut offsets = vec![0usize; spec.bases.len()];
    let mut init = Vec::new();
    for (i, b) in spec.bases.iter().enumerate().skip(2) {
        offsets[i] = init.len();
        init.extend_from_slice(&b.init);
    }
    let mv = |v: &ViewSpec| {
        if v.base < 2 {
            v.clone()
        } else {
            ViewSpec {
                base: 2,
                offset: v.offset + offsets[v.base],
                ..v.clone()
            }
        }
    };
    let ops = spec
        .ops
        .iter()
        .map(|op| match op {
            OpSpec::TimeUpdate { .. } | OpSpec::Host { .. } => op.clone(),
            OpSpec::Reset { dst, value } => OpSpec::Reset {
                dst: mv(dst),
                value: *value,
            },
            OpSpec::Copy {
                src,
                dst,
                src_index,
                dst_index,
                inc,
            } => OpSpec::Copy {
                src: mv(src),
                dst: mv(dst),
                src_index: src_index.clone(),
                dst_index: dst_index.clone(),
                inc: *inc,
            },
            OpSpec::ElementwiseInc { a, x, y } => OpSpec::ElementwiseInc {
                a: mv(a),
                x: mv(x),
                y: mv(y),
            },
            OpSpec::DotInc { a, x, y } => OpSpec::DotInc {
                a: mv(a),
                x: mv(x),
                y: mv(y),
            },
            OpSpec::BsrDotInc {
                a,
                x,
                y,
                indices,
                indptr,
            } => OpSpec::BsrDotInc {
                a: mv(a),
                x: mv(x),
                y: mv(y),
                indices: indices.clone(),
                indptr: indptr.clone(),
            },
            OpSpec::Neurons {
                kind,
                j,
                output,
                voltage,
                refractory,
            } => OpSpec::Neurons {
                kind: *kind,
                j: mv(j),
                output: mv(output),
                voltage: voltage.as_ref().map(mv),
                refractory: refractory.as_ref().map(mv),
            },
            OpSpec::LinearFilter {
                input,
                output,
                state,
                filter,
                mode,
            } => OpSpec::LinearFilter {
                input: mv(input),
                output: mv(output),
                state: mv(state),
                filter: filter.clone(),
                mode: *mode,
            },
        })
        .collect();
    ProgramSpec {
        dt: spec.dt,
        bases: vec![spec.bases[0].clone(), spec.bases[1].clone(), base(&init)],
        ops,
        probes: spec
            .probes
            .iter()
            .map(|p| ProbeSpec {
                view: mv(&p.view),
                period: p.period,
            })
            .collect(),
        step: spec.step.clone(),
    }
}

/// Runs `spec` in place and packed, and checks both give the same bits.
fn same_in_place_and_gathered(spec: ProgramSpec, steps: u64) {
    let gathered = run(packed(&spec), steps);
    let direct = run(spec.clone(), steps);
    let mut flat = Vec::new();
    for i in 2..spec.bases.len() {
        flat.extend_from_slice(direct.base(i).unwrap());
    }
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(gathered.base(2).unwrap()), bits(&flat), "memory");
    for p in 0..spec.probes.len() {
        assert_eq!(
            bits(gathered.probe_data(p).unwrap()),
            bits(direct.probe_data(p).unwrap()),
            "probe {p}"
        );
    }
}

#[test]
fn in_place_and_gathered_ops_agree() {
    // Neurons: a LIF population with every case, and the stateless and
    // spiking rectified-linear models.
    same_in_place_and_gathered(lif_population(203, -0.5, 0.02).0, 300);
    same_in_place_and_gathered(lif_population(203, -0.5, 0.01).0, 300);
    let relus = |kind: NeuronKind, with_v: bool| {
        program(
            vec![base(&[2.0, -0.5, 700.0]), base(&[0.0; 3]), base(&[0.25; 3])],
            vec![OpSpec::Neurons {
                kind,
                j: ViewSpec::range(2, 0, 3),
                output: ViewSpec::range(3, 0, 3),
                voltage: with_v.then(|| ViewSpec::range(4, 0, 3)),
                refractory: None,
            }],
            vec![ProbeSpec {
                view: ViewSpec::range(3, 0, 3),
                period: 1.0,
            }],
        )
    };
    same_in_place_and_gathered(
        relus(NeuronKind::RectifiedLinear { amplitude: 0.5 }, false),
        3,
    );
    same_in_place_and_gathered(
        relus(NeuronKind::SpikingRectifiedLinear { amplitude: 1.0 }, true),
        5,
    );
    // Filters in every mode, with a growing input (the Copy before them).
    for mode in [WriteMode::Set, WriteMode::Inc, WriteMode::Update] {
        for (filter, nx) in [
            (FilterKind::OneX { a: 0.8, b: 0.2 }, 1),
            (FilterKind::NoX { d: 3.0 }, 0),
            (
                FilterKind::NoD {
                    a: vec![0.5, 0.1, 0.0, 0.25],
                    b: vec![1.0, 2.0],
                    c: vec![1.0, -1.0],
                },
                2,
            ),
            (
                FilterKind::General {
                    a: vec![0.5, 0.1, 0.0, 0.25],
                    b: vec![1.0, 2.0],
                    c: vec![1.0, -1.0],
                    d: 0.5,
                },
                2,
            ),
        ] {
            let mut spec = filter_program(filter, nx, &[0.5], 1.0, mode);
            spec.bases.push(base(&[0.125]));
            spec.ops.insert(
                1,
                OpSpec::Copy {
                    src: ViewSpec::range(5, 0, 1),
                    dst: ViewSpec::range(2, 0, 1),
                    src_index: None,
                    dst_index: None,
                    inc: true,
                },
            );
            same_in_place_and_gathered(spec, 4);
        }
    }
    // DotInc (matrix, one column, scalar times vector), ElementwiseInc with
    // broadcasting, Copy set, increment and broadcast of one element.
    let m: Vec<f64> = (0..35).map(|k| (k as f64 * 0.37).sin()).collect();
    let spec = program(
        vec![
            base(&m),                                       // 2: A, 5 x 7
            base(&[0.5, -1.0, 2.0, 0.25, 3.0, -0.75, 1.5]), // 3: x
            base(&[0.0; 5]),                                // 4: y
            base(&[2.0]),                                   // 5: scalar
            base(&[0.0; 7]),                                // 6: copy target
            base(&[0.0; 10]),                               // 7: elementwise y (2 x 5)
        ],
        vec![
            OpSpec::DotInc {
                a: ViewSpec::dense(2, 0, &[5, 7]),
                x: ViewSpec::range(3, 0, 7),
                y: ViewSpec::range(4, 0, 5),
            },
            OpSpec::DotInc {
                a: ViewSpec::dense(2, 0, &[5, 1]),
                x: ViewSpec::range(5, 0, 1),
                y: ViewSpec::range(4, 0, 5),
            },
            OpSpec::DotInc {
                a: ViewSpec::scalar(5, 0),
                x: ViewSpec::range(3, 0, 7),
                y: ViewSpec::range(6, 0, 7),
            },
            OpSpec::Copy {
                src: ViewSpec::range(3, 0, 7),
                dst: ViewSpec::range(6, 0, 7),
                src_index: None,
                dst_index: None,
                inc: true,
            },
            OpSpec::Copy {
                src: ViewSpec::range(5, 0, 1),
                dst: ViewSpec::range(6, 2, 3),
                src_index: None,
                dst_index: None,
                inc: false,
            },
            OpSpec::Copy {
                src: ViewSpec::range(5, 0, 1),
                dst: ViewSpec::range(6, 1, 2),
                src_index: None,
                dst_index: None,
                inc: true,
            },
            OpSpec::ElementwiseInc {
                a: ViewSpec::dense(4, 0, &[1, 5]),
                x: ViewSpec::dense(3, 0, &[2, 1]),
                y: ViewSpec::dense(7, 0, &[2, 5]),
            },
        ],
        vec![ProbeSpec {
            view: ViewSpec::range(4, 0, 5),
            period: 1.0,
        }],
    );
    same_in_place_and_gathered(spec.clone(), 3);
    for (rows, cols) in [(2, 3), (3, 1)] {
        same_in_place_and_gathered(bsr_program(rows, cols, &[2, 0, 2, 1], &[0, 2, 2, 4]), 3);
        same_in_place_and_gathered(bsr_program(rows, cols, &[1, 0], &[0, 1, 1, 2]), 3);
    }
    // And the values. y gains A x + 2 A[0, 0..5] (the first five elements
    // of A as a 5 x 1 matrix) a step; the copy target gains 2 x + x, then
    // [2..5] is set to 2 and [1..3] gains 2.
    let p = run(spec, 3);
    let x = [0.5, -1.0, 2.0, 0.25, 3.0, -0.75, 1.5];
    let y: Vec<f64> = (0..5)
        .map(|r| 3.0 * ((0..7).map(|c| m[r * 7 + c] * x[c]).sum::<f64>() + 2.0 * m[r]))
        .collect();
    for (got, want) in p.base(4).unwrap().iter().zip(&y) {
        assert!((got - want).abs() < 1e-12, "y {got} vs {want}");
    }
    assert_eq!(
        p.base(6).unwrap(),
        &[
            9.0 * x[0],
            9.0 * x[1] + 6.0,
            4.0,
            2.0,
            2.0,
            9.0 * x[5],
            9.0 * x[6]
        ]
    );
}

/// Distance in ulps between two finite f64 of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64).abs_diff(b.to_bits() as i64)
}

/// Arguments over [-SMALL, SMALL]: evenly spaced, and log-spaced near 0
/// on both sides.
fn small_arguments() -> Vec<f64> {
    let n = 400_000;
    let mut xs: Vec<f64> = (0..=n)
        .map(|k| kernels::SMALL * (2.0 * k as f64 / n as f64 - 1.0))
        .collect();
    for k in 0..2000 {
        let x = 10f64.powf(-300.0 + 298.8 * k as f64 / 2000.0);
        xs.extend([x, -x]);
    }
    xs
}

#[test]
fn small_argument_expm1_and_log1p_are_within_one_ulp_of_libm() {
    let (mut worst_e, mut worst_l, mut exact) = (0, 0, 0usize);
    let xs = small_arguments();
    for &x in &xs {
        let (e, l) = (kernels::expm1_small(x), kernels::log1p_small(x));
        worst_e = worst_e.max(ulps(e, x.exp_m1()));
        worst_l = worst_l.max(ulps(l, x.ln_1p()));
        exact += usize::from(e == x.exp_m1() && l == x.ln_1p());
    }
    assert!(
        worst_e <= 1 && worst_l <= 1,
        "expm1 {worst_e} ulp, log1p {worst_l} ulp"
    );
    // Mostly the same bits.
    assert!(
        exact as f64 > 0.9 * xs.len() as f64,
        "{exact} of {}",
        xs.len()
    );
    // Zero maps to zero (of either sign: the sign of a zero result is not
    // used, a zero argument takes the precomputed `none`).
    for zero in [0.0, -0.0] {
        assert_eq!(kernels::expm1_small(zero), 0.0);
        assert_eq!(kernels::log1p_small(zero), 0.0);
    }
}
