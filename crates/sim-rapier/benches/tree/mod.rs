//! The kernels of one multibody substep for a kinematic tree shaped like the
//! hexapod (a free base, six legs of three revolute joints: 24 degrees of
//! freedom), computed two ways:
//!
//! - dense, the way rapier 0.36.1 does it (`Multibody::update_mass_matrix`):
//!   each link's 6 x 24 body Jacobian through a `quadform` into two 24 x 24
//!   matrices (with and without the gyroscopic term), each LU-factorised with
//!   pivoting, then one LU solve per constraint row;
//! - with branch-induced sparsity (Featherstone, "Efficient factorization of
//!   the joint-space inertia matrix for branched kinematic trees", IJRR 24(6),
//!   2005): a link's Jacobian is nonzero only in its ancestors' columns, the
//!   mass matrix only where one degree of freedom is an ancestor of the
//!   other, and eliminating the degrees of freedom leaves first (the order
//!   that parent-first numbering gives backwards) fills in nothing.
//!
//! This is our own code for `docs/performance/sim-rapier.md`'s design note:
//! the bench `tree_sparsity` times both, `tests/tree_kernels.rs` checks that
//! they agree. Values are made up but shaped as rapier's (a 6 x 6 body mass
//! `diag(m, m, m) ⊕ I`, armature on the joint diagonal).

use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Matrix6, OMatrix, U3, U6, Vector3};

/// A body Jacobian: 6 rows (linear, angular), a column per degree of
/// freedom, as rapier's `Jacobian` type.
pub type Jacobian = OMatrix<f32, U6, Dyn>;

/// Degrees of freedom: the free base's 6 and 18 joints.
pub const NDOFS: usize = 24;
/// No parent.
const ROOT: usize = usize::MAX;

/// One rigid link: its body mass, the extra gyroscopic term (times dt) of
/// the accelerated matrix, and its body Jacobian, dense and compact.
pub struct Link {
    /// Ancestor degrees of freedom and its own, ascending.
    pub dofs: Vec<usize>,
    /// 6 x NDOFS, zero outside `dofs` (rapier's layout).
    pub jacobian: Jacobian,
    /// 6 x dofs.len(): the nonzero columns of `jacobian`.
    pub compact: Jacobian,
    /// `diag(m, m, m) ⊕ I`.
    pub mass: Matrix6<f32>,
    /// `mass` with `dt (ω× I − (I ω)×)` added to its angular block.
    pub mass_gyro: Matrix6<f32>,
}

/// The hexapod-shaped tree.
pub struct Tree {
    /// Parent of each degree of freedom (the previous one of a multi-DoF
    /// joint, the last of the parent link's for a link's first).
    pub parent: [usize; NDOFS],
    /// Base, then leg by leg coxa, femur, tibia.
    pub links: Vec<Link>,
    /// Joint-space diagonal added to both matrices (armature, damping dt).
    pub diagonal: [f32; NDOFS],
}

fn value(seed: usize) -> f32 {
    // A fixed, irregular sequence in (-1, 1).
    ((seed as f32) * 0.618_034 + 0.3).sin() * ((seed as f32) * 0.127).cos()
}

fn skew(v: Vector3<f32>) -> Matrix3<f32> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Tree {
    /// The hexapod's tree with made-up link masses, inertias and Jacobians,
    /// and a gyroscopic term for angular velocity `omega` over `dt`.
    pub fn hexapod(dt: f32) -> Self {
        let mut parent = [ROOT; NDOFS];
        for (k, p) in parent.iter_mut().enumerate().take(6).skip(1) {
            *p = k - 1;
        }
        let mut links = Vec::new();
        let mut seed = 1;
        let mut push = |dofs: Vec<usize>, mass_kg: f32| {
            let mut jacobian = Jacobian::zeros(NDOFS);
            for &d in &dofs {
                for r in 0..6 {
                    seed += 1;
                    jacobian[(r, d)] = value(seed) + if d < 6 && r == d { 2.0 } else { 0.0 };
                }
            }
            let mut compact = Jacobian::zeros(dofs.len());
            for (c, &d) in dofs.iter().enumerate() {
                compact.set_column(c, &jacobian.column(d));
            }
            seed += 1;
            let a = Matrix3::from_fn(|r, c| value(seed * 7 + r * 3 + c)) * (0.1 * mass_kg);
            let inertia = a * a.transpose() + Matrix3::identity() * (1e-3 * mass_kg);
            let omega = Vector3::new(value(seed + 1), value(seed + 2), value(seed + 3)) * 3.0;
            let gyro = (skew(omega) * inertia - skew(inertia * omega)) * dt;
            let mut mass = Matrix6::zeros();
            mass.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(mass_kg);
            mass.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
            let mut mass_gyro = mass;
            mass_gyro
                .fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(inertia + gyro));
            links.push(Link {
                dofs,
                jacobian,
                compact,
                mass,
                mass_gyro,
            });
        };
        push((0..6).collect(), 1.2);
        for leg in 0..6 {
            for role in 0..3 {
                let first = 6 + 3 * leg;
                let mut dofs: Vec<usize> = (0..6).collect();
                dofs.extend(first..=first + role);
                push(dofs, [0.06, 0.08, 0.05][role]);
            }
        }
        for leg in 0..6 {
            let first = 6 + 3 * leg;
            parent[first] = 5;
            parent[first + 1] = first;
            parent[first + 2] = first + 1;
        }
        let mut diagonal = [0.0; NDOFS];
        for d in diagonal.iter_mut().skip(6) {
            *d = 0.0073 + 2.093 / 240.0;
        }
        Self {
            parent,
            links,
            diagonal,
        }
    }

    /// The two matrices rapier builds, densely: per link
    /// `Jᵀ M J` over all 24 columns (nalgebra `quadform`), twice.
    pub fn assemble_dense(&self, m: &mut DMatrix<f32>, m_acc: &mut DMatrix<f32>) {
        m.fill(0.0);
        m_acc.fill(0.0);
        for l in &self.links {
            m.quadform(1.0, &l.mass, &l.jacobian, 1.0);
            m_acc.quadform(1.0, &l.mass_gyro, &l.jacobian, 1.0);
        }
        for (d, &v) in self.diagonal.iter().enumerate() {
            m[(d, d)] += v;
            m_acc[(d, d)] += v;
        }
    }

    /// The same matrices over each link's ancestor columns only: the common
    /// `Jᵀ M J` block once, the gyroscopic part (angular rows only) added to
    /// the accelerated copy, into buffers allocated once (`Scratch`).
    /// Entries outside the tree's pattern are not touched (they stay zero).
    pub fn assemble_tree(&self, w: &mut Scratch, m: &mut DMatrix<f32>, m_acc: &mut DMatrix<f32>) {
        for i in 0..NDOFS {
            for j in self.ancestors_and_self(i) {
                m[(i, j)] = 0.0;
                m[(j, i)] = 0.0;
                m_acc[(i, j)] = 0.0;
                m_acc[(j, i)] = 0.0;
            }
        }
        for (l, s) in self.links.iter().zip(&mut w.links) {
            let k = l.dofs.len();
            s.tmp.gemm(1.0, &l.mass, &l.compact, 0.0);
            s.block.gemm_tr(1.0, &l.compact, &s.tmp, 0.0);
            let jw = l.compact.fixed_rows::<3>(3);
            let gyro = l.mass_gyro.fixed_view::<3, 3>(3, 3) - l.mass.fixed_view::<3, 3>(3, 3);
            s.tmp_w.gemm(1.0, &gyro, &jw, 0.0);
            s.extra.gemm_tr(1.0, &jw, &s.tmp_w, 0.0);
            for b in 0..k {
                let j = l.dofs[b];
                for a in 0..k {
                    let i = l.dofs[a];
                    m[(i, j)] += s.block[(a, b)];
                    m_acc[(i, j)] += s.block[(a, b)] + s.extra[(a, b)];
                }
            }
        }
        for (d, &v) in self.diagonal.iter().enumerate() {
            m[(d, d)] += v;
            m_acc[(d, d)] += v;
        }
    }

    fn ancestors_and_self(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        core::iter::successors(Some(i), move |&j| {
            Some(self.parent[j]).filter(|&p| p != ROOT)
        })
    }

    /// The tree-ordered factorisation of `h` (see [`Factor`]).
    pub fn factor(&self, h: &DMatrix<f32>, f: &mut Factor) -> f32 {
        f.load(h);
        f.factor()
    }
}

/// Per-link buffers of [`Tree::assemble_tree`], allocated once.
pub struct Scratch {
    links: Vec<LinkScratch>,
}

struct LinkScratch {
    tmp: Jacobian,
    tmp_w: OMatrix<f32, U3, Dyn>,
    block: DMatrix<f32>,
    extra: DMatrix<f32>,
}

impl Scratch {
    /// Buffers sized for `tree`'s links.
    pub fn new(tree: &Tree) -> Self {
        let links = tree
            .links
            .iter()
            .map(|l| {
                let k = l.dofs.len();
                LinkScratch {
                    tmp: Jacobian::zeros(k),
                    tmp_w: OMatrix::<f32, U3, Dyn>::zeros(k),
                    block: DMatrix::zeros(k, k),
                    extra: DMatrix::zeros(k, k),
                }
            })
            .collect();
        Self { links }
    }
}

/// A matrix with the tree's pattern in compact form, and its factorisation
/// without fill-in or pivoting. Row `k` keeps its entries at `k`'s
/// ancestors in the order parent, grandparent, ..., root: `upper` holds
/// `h[(k, a)]`, `lower` holds `h[(a, k)]`. An ancestor `i` of `k` at place
/// `p` of `k`'s list has as its own list the rest of `k`'s after `p`, so
/// eliminating `k` updates row `i` along contiguous slices.
///
/// The degrees of freedom are eliminated last-first (each after all its
/// descendants), each against its ancestors only. Afterwards `lower` holds
/// the multipliers, `upper` the eliminated rows and `diag` the pivots'
/// inverses.
/// Valid for the non-symmetric accelerated matrix too: it is the mass
/// matrix (positive definite) plus terms of order dt, so no pivot nears
/// zero.
pub struct Factor {
    start: Vec<usize>,
    ancestors: Vec<usize>,
    upper: Vec<f32>,
    lower: Vec<f32>,
    diag: Vec<f32>,
}

impl Factor {
    /// Storage for `tree`'s pattern.
    pub fn new(tree: &Tree) -> Self {
        let mut start = vec![0];
        let mut ancestors = Vec::new();
        for k in 0..NDOFS {
            ancestors.extend(tree.ancestors_and_self(k).skip(1));
            start.push(ancestors.len());
        }
        let n = ancestors.len();
        Self {
            start,
            ancestors,
            upper: vec![0.0; n],
            lower: vec![0.0; n],
            diag: vec![0.0; NDOFS],
        }
    }

    /// Gathers `h`'s entries in the pattern.
    pub fn load(&mut self, h: &DMatrix<f32>) {
        for k in 0..NDOFS {
            self.diag[k] = h[(k, k)];
            for p in self.start[k]..self.start[k + 1] {
                let a = self.ancestors[p];
                self.upper[p] = h[(k, a)];
                self.lower[p] = h[(a, k)];
            }
        }
    }

    /// Factorises in place; returns the smallest pivot's magnitude.
    pub fn factor(&mut self) -> f32 {
        let mut smallest = f32::INFINITY;
        for k in (0..NDOFS).rev() {
            let pivot = self.diag[k];
            smallest = smallest.min(pivot.abs());
            let inv = 1.0 / pivot;
            self.diag[k] = inv;
            let (sk, ek) = (self.start[k], self.start[k + 1]);
            let m = ek - sk;
            for p in 0..m {
                let i = self.ancestors[sk + p];
                let si = self.start[i];
                let multiplier = self.lower[sk + p] * inv;
                self.lower[sk + p] = multiplier;
                let u_ki = self.upper[sk + p];
                self.diag[i] -= multiplier * u_ki;
                for q in p + 1..m {
                    let t = si + q - p - 1;
                    self.upper[t] -= multiplier * self.upper[sk + q];
                    self.lower[t] -= self.lower[sk + q] * inv * u_ki;
                }
            }
        }
        smallest
    }

    /// Solves `h x = b` in place with the factorised matrix.
    pub fn solve(&self, b: &mut DVector<f32>) {
        for k in (0..NDOFS).rev() {
            let bk = b[k];
            for p in self.start[k]..self.start[k + 1] {
                b[self.ancestors[p]] -= self.lower[p] * bk;
            }
        }
        for k in 0..NDOFS {
            let mut s = b[k];
            for p in self.start[k]..self.start[k + 1] {
                s -= self.upper[p] * b[self.ancestors[p]];
            }
            b[k] = s * self.diag[k];
        }
    }
}
