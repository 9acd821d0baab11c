//! The crate's one error type: every fallible call names what was wrong.

use std::fmt;

use thiserror::Error;

/// Everything that can go wrong when building, running or training a network.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SnnError {
    /// A value that must be finite was NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input was bad.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A parameter is outside the range the model accepts.
    #[error("{what} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A count (neurons, dimensions, trials, iterations) must be at least one.
    #[error("{what} must be at least 1, got {value}")]
    ZeroCount {
        /// Which count.
        what: &'static str,
        /// The offending value.
        value: i64,
    },
    /// Sizes of connected objects, matrices or inputs disagree.
    #[error("dimension mismatch in {context}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Where the mismatch was found.
        context: String,
        /// The size that was expected.
        expected: usize,
        /// The size that was given.
        got: usize,
    },
    /// An id does not belong to this network.
    #[error("unknown {kind} id {index}")]
    UnknownId {
        /// Ensemble, node, connection or probe.
        kind: &'static str,
        /// The id's index.
        index: usize,
    },
    /// Connections without a delaying synapse form a cycle: the step order is undefined.
    #[error("connections without a one-step synapse form a cycle through {object}")]
    AlgebraicLoop {
        /// An object on the cycle.
        object: String,
    },
    /// The regularised least-squares system could not be solved.
    #[error("decoder solve failed: {0}")]
    Solver(SolverFailure),
    /// A CSV file of behavioural data could not be used.
    #[error("malformed CSV at line {line}: {message}")]
    Csv {
        /// 1-based line of the problem (0 when the file as a whole is bad).
        line: u64,
        /// What was wrong.
        message: String,
    },
    /// A file could not be opened or read (the OS error's kind and text are kept,
    /// so the error stays `Clone` and comparable).
    #[error("cannot read {}: {message}", .path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What the OS said went wrong (`NotFound`, `PermissionDenied`, ...).
        kind: std::io::ErrorKind,
        /// The OS error's text.
        message: String,
    },
    /// The robot stands exactly on the predator: no strike direction exists.
    #[error("robot and toad are at the same position: the stimulus angle is undefined")]
    CoincidentPositions,
    /// An operator program (the `program` module) is malformed: a view outside
    /// its base, mismatched shapes, a bad parameter, a write to a read-only signal.
    #[error("bad operator program: {op}: {problem}")]
    BadProgram {
        /// The operator (index and kind) or part of the program at fault.
        op: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A host callback of an operator program reported a failure; the caller
    /// that supplied the callback holds the details.
    #[error("host callback of operator {op} failed")]
    HostFailed {
        /// Index of the operator in the program.
        op: usize,
    },
    /// A value computed while running a program was NaN or infinite where the
    /// model cannot use it (e.g. a neuron's input current).
    #[error("non-finite {what} at step {step}, operator {op}")]
    NonFiniteState {
        /// Which quantity.
        what: &'static str,
        /// Index of the operator.
        op: usize,
        /// The step (1-based) being computed.
        step: u64,
    },
    /// Training diverged or produced a non-finite loss.
    #[error("training diverged at epoch {epoch}: loss {loss}")]
    TrainingDiverged {
        /// The epoch at which it happened.
        epoch: usize,
        /// The loss value.
        loss: f64,
    },
}

/// Why the regularised least-squares decoder solve ([`crate::LstsqL2`]) failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolverFailure {
    /// The Cholesky factorisation of `A^T A + m sigma^2 I` broke down.
    NotPositiveDefinite,
    /// The triangular solves with the Cholesky factor failed.
    SingularFactor,
    /// The solve produced NaN or infinite decoders.
    NonFiniteDecoders,
}

impl fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NotPositiveDefinite => {
                "A^T A + m sigma^2 I is not positive definite (try reg > 0)"
            }
            Self::SingularFactor => "singular Cholesky factor",
            Self::NonFiniteDecoders => "non-finite decoders",
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, SnnError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SnnError::NonFinite { what, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, SnnError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SnnError::OutOfRange {
            what,
            value,
            expected: "must be > 0",
        })
    }
}

/// Checks that a count is at least one.
pub(crate) fn count(what: &'static str, value: usize) -> Result<usize, SnnError> {
    if value == 0 {
        Err(SnnError::ZeroCount { what, value: 0 })
    } else {
        Ok(value)
    }
}

/// Converts a signed count from a user (CLI, Python) into a checked `usize`.
///
/// Zero and negative values are a [`SnnError::ZeroCount`] naming `what`.
pub fn checked_count(what: &'static str, value: i64) -> Result<usize, SnnError> {
    if value < 1 {
        Err(SnnError::ZeroCount { what, value })
    } else {
        usize::try_from(value).map_err(|_| SnnError::OutOfRange {
            what,
            value: value as f64,
            expected: "must fit in usize",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solver_failures_keep_their_messages() {
        let text = |f| SnnError::Solver(f).to_string();
        assert_eq!(
            text(SolverFailure::NotPositiveDefinite),
            "decoder solve failed: A^T A + m sigma^2 I is not positive definite (try reg > 0)"
        );
        assert_eq!(
            text(SolverFailure::SingularFactor),
            "decoder solve failed: singular Cholesky factor"
        );
        assert_eq!(
            text(SolverFailure::NonFiniteDecoders),
            "decoder solve failed: non-finite decoders"
        );
    }
}
