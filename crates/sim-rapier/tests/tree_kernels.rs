//! The tree-sparse mass-matrix kernels of the design note (`benches/tree/`)
//! against the dense ones rapier uses: the same matrices, the same solves.

use nalgebra::{DMatrix, DVector};

#[path = "../benches/tree/mod.rs"]
mod tree;
use tree::{Factor, NDOFS, Scratch, Tree};

fn matrices(t: &Tree) -> [DMatrix<f32>; 4] {
    let mut dense = [DMatrix::zeros(NDOFS, NDOFS), DMatrix::zeros(NDOFS, NDOFS)];
    let mut sparse = [
        DMatrix::from_element(NDOFS, NDOFS, 0.0),
        DMatrix::zeros(NDOFS, NDOFS),
    ];
    let [d0, d1] = &mut dense;
    t.assemble_dense(d0, d1);
    let [s0, s1] = &mut sparse;
    t.assemble_tree(&mut Scratch::new(t), s0, s1);
    let [a, b] = dense;
    let [c, d] = sparse;
    [a, b, c, d]
}

/// Is `i` an ancestor of `j` (or `j` itself) in the tree?
fn related(t: &Tree, i: usize, j: usize) -> bool {
    let up = |mut k: usize, target: usize| loop {
        if k == target {
            return true;
        }
        if k == usize::MAX || t.parent[k] == usize::MAX {
            return false;
        }
        k = t.parent[k];
    };
    up(i, j) || up(j, i)
}

#[test]
fn the_tree_assembly_is_the_dense_one_and_the_pattern_is_the_trees() {
    let t = Tree::hexapod(1.0 / 240.0);
    let [m, m_acc, s, s_acc] = matrices(&t);
    let scale = m.amax();
    assert!((&m - &s).amax() <= 1e-5 * scale, "{}", (&m - &s).amax());
    assert!((&m_acc - &s_acc).amax() <= 1e-5 * scale);
    let mut outside = 0;
    for i in 0..NDOFS {
        for j in 0..NDOFS {
            if !related(&t, i, j) {
                outside += 1;
                assert_eq!(m[(i, j)], 0.0, "({i}, {j}) outside the pattern");
            }
        }
    }
    // 24 x 24 = 576 entries; 306 are in the pattern (the base's 36, each leg's
    // three joints with the base's six and each other).
    assert_eq!(outside, 576 - 306);
    // The plain matrix is symmetric, the accelerated one is not (the
    // gyroscopic term): the factorisation must not assume symmetry.
    let (asym, asym_acc) = (
        (&m - m.transpose()).amax(),
        (&m_acc - m_acc.transpose()).amax(),
    );
    let eps = f32::EPSILON * scale;
    assert!(asym <= 4.0 * eps, "{asym}");
    assert!(asym_acc > 100.0 * eps, "{asym_acc}");
}

#[test]
fn tree_factor_and_solve_match_the_dense_lu() {
    let t = Tree::hexapod(1.0 / 240.0);
    let [m, m_acc, ..] = matrices(&t);
    for h in [m, m_acc] {
        let lu = h.clone().lu();
        let mut f = Factor::new(&t);
        let smallest = t.factor(&h, &mut f);
        assert!(smallest > 1e-4, "pivot {smallest}");
        for r in 0..8 {
            let b = DVector::from_fn(NDOFS, |i, _| ((r * 31 + i * 7) as f32 * 0.41).sin());
            let mut x = b.clone();
            f.solve(&mut x);
            let x_lu = lu.solve(&b).unwrap();
            let residual = (&h * &x - &b).amax();
            assert!(residual <= 1e-4 * b.amax(), "residual {residual}");
            assert!(
                (&x - &x_lu).amax() <= 1e-3 * x_lu.amax(),
                "{} vs LU",
                (&x - &x_lu).amax()
            );
        }
    }
}
