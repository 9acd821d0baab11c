//! One multibody substep's mass-matrix work for the hexapod's 24-DoF tree,
//! dense as rapier 0.36.1 does it against branch-induced sparsity
//! (`benches/tree/mod.rs`; the design note in
//! `docs/performance/sim-rapier.md`). `cargo bench -p sim-rapier --bench
//! tree_sparsity`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};

mod tree;
use tree::{Factor, NDOFS, Scratch, Tree};

/// Constraint rows per substep that each need a solve with the mass matrix
/// (18 servo motors and about 14 contact rows on a tripod's feet).
const ROWS: usize = 32;

fn substep(c: &mut Criterion) {
    let t = Tree::hexapod(1.0 / 240.0);
    let mut m = DMatrix::zeros(NDOFS, NDOFS);
    let mut m_acc = DMatrix::zeros(NDOFS, NDOFS);
    let rhs: Vec<DVector<f32>> = (0..ROWS)
        .map(|r| DVector::from_fn(NDOFS, |i, _| ((r * NDOFS + i) as f32).sin()))
        .collect();
    let mut scratch = Scratch::new(&t);
    let (mut f, mut f_acc) = (Factor::new(&t), Factor::new(&t));
    let mut g = c.benchmark_group("tree_sparsity");

    g.bench_function("assemble_dense", |b| {
        b.iter(|| {
            t.assemble_dense(&mut m, &mut m_acc);
            black_box(m[(0, 0)] + m_acc[(0, 0)]);
        })
    });
    g.bench_function("assemble_tree", |b| {
        b.iter(|| {
            t.assemble_tree(&mut scratch, &mut m, &mut m_acc);
            black_box(m[(0, 0)] + m_acc[(0, 0)]);
        })
    });

    t.assemble_dense(&mut m, &mut m_acc);
    g.bench_function("factor_dense_lu_x2", |b| {
        b.iter(|| {
            let a = m.clone().lu();
            let b2 = m_acc.clone().lu();
            black_box((a.determinant(), b2.determinant()));
        })
    });
    g.bench_function("factor_tree_x2", |b| {
        b.iter(|| black_box(t.factor(&m, &mut f) + t.factor(&m_acc, &mut f_acc)))
    });

    let lu = m.clone().lu();
    let mut x = DVector::zeros(NDOFS);
    g.bench_function("solve_dense_lu_x32", |b| {
        b.iter(|| {
            for r in &rhs {
                x.copy_from(r);
                lu.solve_mut(&mut x);
                black_box(x[0]);
            }
        })
    });
    t.factor(&m, &mut f);
    g.bench_function("solve_tree_x32", |b| {
        b.iter(|| {
            for r in &rhs {
                x.copy_from(r);
                f.solve(&mut x);
                black_box(x[0]);
            }
        })
    });

    // The whole: two matrices, two factorisations, ROWS solves with the first
    // and one with the second.
    g.bench_function("substep_dense", |b| {
        b.iter(|| {
            t.assemble_dense(&mut m, &mut m_acc);
            let lu = m.clone().lu();
            let lu_acc = m_acc.clone().lu();
            for r in &rhs {
                x.copy_from(r);
                lu.solve_mut(&mut x);
            }
            x.copy_from(&rhs[0]);
            lu_acc.solve_mut(&mut x);
            black_box(x[0]);
        })
    });
    g.bench_function("substep_tree", |b| {
        b.iter(|| {
            t.assemble_tree(&mut scratch, &mut m, &mut m_acc);
            t.factor(&m, &mut f);
            t.factor(&m_acc, &mut f_acc);
            for r in &rhs {
                x.copy_from(r);
                f.solve(&mut x);
            }
            x.copy_from(&rhs[0]);
            f_acc.solve(&mut x);
            black_box(x[0]);
        })
    });
    g.finish();
}

criterion_group!(benches, substep);
criterion_main!(benches);
