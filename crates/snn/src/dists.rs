//! Distributions for NEF parameters, with Nengo's defaults.

use rand::Rng;
use rand_distr::{Distribution as _, StandardNormal};

use crate::error::{SnnError, finite};

/// A distribution of scalars or of d-dimensional points.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Dist {
    /// Uniform on `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal with the given mean and standard deviation.
    Gaussian {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// Uniform over the unit ball (`surface = false`) or the unit sphere.
    UniformHypersphere {
        /// Sample the surface only.
        surface: bool,
    },
    /// Uniformly chosen rows of the given points (each `d` long).
    Choice {
        /// The candidate points.
        points: Vec<Vec<f64>>,
    },
}

impl Dist {
    /// Nengo's default max rates: U(200, 400) Hz.
    pub fn default_max_rates() -> Self {
        Dist::Uniform {
            low: 200.0,
            high: 400.0,
        }
    }

    /// Nengo's default intercepts: U(-1, 0.9).
    pub fn default_intercepts() -> Self {
        Dist::Uniform {
            low: -1.0,
            high: 0.9,
        }
    }

    /// Nengo's default encoders: uniform on the unit sphere.
    pub fn default_encoders() -> Self {
        Dist::UniformHypersphere { surface: true }
    }

    /// Nengo's default evaluation points: uniform in the unit ball.
    pub fn default_eval_points() -> Self {
        Dist::UniformHypersphere { surface: false }
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), SnnError> {
        match self {
            Dist::Uniform { low, high } => {
                finite("uniform low", *low)?;
                finite("uniform high", *high)?;
                if high < low {
                    return Err(SnnError::OutOfRange {
                        what: "uniform high",
                        value: *high,
                        expected: "must be >= low",
                    });
                }
            }
            Dist::Gaussian { mean, std } => {
                finite("gaussian mean", *mean)?;
                finite("gaussian std", *std)?;
                if *std < 0.0 {
                    return Err(SnnError::OutOfRange {
                        what: "gaussian std",
                        value: *std,
                        expected: "must be >= 0",
                    });
                }
            }
            Dist::UniformHypersphere { .. } => {}
            Dist::Choice { points } => {
                if points.is_empty() {
                    return Err(SnnError::ZeroCount {
                        what: "choice points",
                        value: 0,
                    });
                }
                for p in points {
                    for &v in p {
                        finite("choice point", v)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Draws `n` points of dimension `d`, row-major (`n * d` values).
    pub fn sample<R: Rng + ?Sized>(
        &self,
        n: usize,
        d: usize,
        rng: &mut R,
    ) -> Result<Vec<f64>, SnnError> {
        self.validate()?;
        let mut out = Vec::with_capacity(n * d);
        match self {
            Dist::Uniform { low, high } => {
                for _ in 0..n * d {
                    out.push(low + (high - low) * rng.random::<f64>());
                }
            }
            Dist::Gaussian { mean, std } => {
                for _ in 0..n * d {
                    let z: f64 = StandardNormal.sample(rng);
                    out.push(mean + std * z);
                }
            }
            Dist::UniformHypersphere { surface } => {
                for _ in 0..n {
                    let start = out.len();
                    let mut norm2 = 0.0;
                    // A zero-length Gaussian draw has probability zero; retry to be safe.
                    while norm2 == 0.0 {
                        out.truncate(start);
                        norm2 = 0.0;
                        for _ in 0..d {
                            let z: f64 = StandardNormal.sample(rng);
                            norm2 += z * z;
                            out.push(z);
                        }
                    }
                    let mut scale = 1.0 / norm2.sqrt();
                    if !surface {
                        scale *= rng.random::<f64>().powf(1.0 / d as f64);
                    }
                    for v in &mut out[start..] {
                        *v *= scale;
                    }
                }
            }
            Dist::Choice { points } => {
                if let Some(p) = points.iter().find(|p| p.len() != d) {
                    return Err(SnnError::DimensionMismatch {
                        context: "choice point".into(),
                        expected: d,
                        got: p.len(),
                    });
                }
                for _ in 0..n {
                    out.extend_from_slice(&points[rng.random_range(0..points.len())]);
                }
            }
        }
        Ok(out)
    }
}

/// Nengo's default number of evaluation points: `max(clip(500 d, 750, 2500), 2 n)`.
pub fn default_n_eval_points(n_neurons: usize, dimensions: usize) -> usize {
    (500 * dimensions).clamp(750, 2500).max(2 * n_neurons)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn hypersphere_surface_has_unit_norm_and_ball_is_inside() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let s = Dist::default_encoders().sample(200, 3, &mut rng).unwrap();
        for p in s.chunks(3) {
            let n: f64 = p.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-12);
        }
        let b = Dist::default_eval_points()
            .sample(4000, 2, &mut rng)
            .unwrap();
        let inside_half = b
            .chunks(2)
            .filter(|p| (p[0] * p[0] + p[1] * p[1]).sqrt() < 0.5)
            .count() as f64;
        // Uniform in the disc: a quarter of the points lie within radius 0.5.
        assert!((inside_half / 4000.0 - 0.25).abs() < 0.03);
    }

    #[test]
    fn nengo_eval_point_counts() {
        assert_eq!(default_n_eval_points(100, 1), 750);
        assert_eq!(default_n_eval_points(100, 2), 1000);
        assert_eq!(default_n_eval_points(5000, 1), 10_000);
        assert_eq!(default_n_eval_points(10, 9), 2500);
    }

    #[test]
    fn bad_distribution_is_an_error() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let d = Dist::Uniform {
            low: 1.0,
            high: 0.0,
        };
        assert!(d.sample(3, 1, &mut rng).is_err());
    }
}
