//! Decoder solvers: Nengo's `LstsqL2` (regularised least squares).

use nalgebra::{DMatrix, linalg::Cholesky};
use rayon::prelude::*;

use crate::error::{SnnError, finite};

/// Regularised least squares, Nengo's `LstsqL2`: minimise
/// `|A X - Y|^2 + m sigma^2 |X|^2` with `sigma = reg * max(A)` and `m` the
/// number of evaluation points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LstsqL2 {
    /// Regularisation relative to the largest activity (0.1 in Nengo).
    pub reg: f64,
}

impl Default for LstsqL2 {
    fn default() -> Self {
        Self { reg: 0.1 }
    }
}

/// Rows of the activity matrix handled per block when forming `A^T A`.
const BLOCK_ROWS: usize = 512;

impl LstsqL2 {
    /// A solver with regularisation `reg`.
    pub fn new(reg: f64) -> Self {
        Self { reg }
    }

    /// Checks reg (finite, >= 0).
    pub fn validate(&self) -> Result<(), SnnError> {
        finite("reg", self.reg)?;
        if self.reg < 0.0 {
            return Err(SnnError::OutOfRange {
                what: "reg",
                value: self.reg,
                expected: "must be >= 0",
            });
        }
        Ok(())
    }

    /// Solves for decoders. `activities` holds `m` rows of `n` rates
    /// (row-major), `targets` `m` rows of `d` values. Returns the decoders as
    /// an `n x d` matrix.
    pub fn solve(
        &self,
        activities: &[f64],
        n: usize,
        targets: &[f64],
        d: usize,
    ) -> Result<DMatrix<f64>, SnnError> {
        self.validate()?;
        if n == 0 || !activities.len().is_multiple_of(n) {
            return Err(SnnError::DimensionMismatch {
                context: "activity matrix".into(),
                expected: n,
                got: activities.len(),
            });
        }
        let m = activities.len() / n;
        if targets.len() != m * d {
            return Err(SnnError::DimensionMismatch {
                context: "decoder targets".into(),
                expected: m * d,
                got: targets.len(),
            });
        }
        let max_a = activities.iter().copied().fold(0.0_f64, f64::max);
        let sigma = self.reg * max_a;
        // Gram matrix and right-hand side, accumulated block by block so that
        // large populations never hold the whole activity matrix twice, and
        // blocks run in parallel.
        let blocks: Vec<usize> = (0..m).step_by(BLOCK_ROWS).collect();
        let partial = |start: usize| {
            let rows = BLOCK_ROWS.min(m - start);
            // Column-major n x rows: column k is the activities of one point.
            let at =
                DMatrix::from_column_slice(n, rows, &activities[start * n..(start + rows) * n]);
            let y = DMatrix::from_row_slice(rows, d, &targets[start * d..(start + rows) * d]);
            let a = at.transpose();
            (&at * &a, &at * &y)
        };
        let (mut gram, rhs) = blocks
            .par_iter()
            .map(|&s| partial(s))
            .reduce_with(|(g1, b1), (g2, b2)| (g1 + g2, b1 + b2))
            .ok_or(SnnError::ZeroCount {
                what: "evaluation points",
                value: 0,
            })?;
        let lambda = m as f64 * sigma * sigma;
        for i in 0..n {
            gram[(i, i)] += lambda;
        }
        let chol = Cholesky::new(gram).ok_or_else(|| {
            SnnError::Solver("A^T A + m sigma^2 I is not positive definite (try reg > 0)".into())
        })?;
        let x = chol.solve(&rhs);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(SnnError::Solver("non-finite decoders".into()));
        }
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unregularised_solve_recovers_exact_weights() {
        // Y = A w exactly: with reg 0 the solver must return w.
        let n = 3;
        let a: Vec<f64> = (0..600).map(|k| ((k * 37 % 101) as f64) / 101.0).collect();
        let w = [0.5, -1.0, 2.0];
        let y: Vec<f64> = a
            .chunks(n)
            .map(|r| r.iter().zip(&w).map(|(x, y)| x * y).sum())
            .collect();
        let x = LstsqL2::new(0.0).solve(&a, n, &y, 1).unwrap();
        for i in 0..n {
            assert!((x[(i, 0)] - w[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn regularisation_shrinks_decoders() {
        let n = 2;
        let a: Vec<f64> = (0..200).map(|k| ((k * 13 % 17) as f64) + 1.0).collect();
        let y: Vec<f64> = a.chunks(n).map(|r| r[0] - r[1]).collect();
        let x0 = LstsqL2::new(0.0).solve(&a, n, &y, 1).unwrap();
        let x1 = LstsqL2::new(0.5).solve(&a, n, &y, 1).unwrap();
        assert!(x1.norm() < x0.norm());
    }

    #[test]
    fn mismatched_sizes_are_errors() {
        assert!(
            LstsqL2::default()
                .solve(&[1.0; 6], 4, &[1.0; 1], 1)
                .is_err()
        );
        assert!(
            LstsqL2::new(-1.0)
                .solve(&[1.0; 4], 2, &[1.0; 2], 1)
                .is_err()
        );
    }
}
