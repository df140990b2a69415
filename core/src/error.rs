//! The one error type of whirl. Every message names what went wrong: the config field, the
//! analysis, or the solver and the time it reached.

/// Errors from building models, validating configs and running analyses.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config value that is missing, malformed or non-physical. `field` is the dotted path
    /// in the config (`model.bearings[1].law.k`).
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// An analysis that does not apply to the model (e.g. a linear analysis of a nonlinear model).
    #[error("{analysis}: {message}")]
    NotApplicable { analysis: String, message: String },
    /// A numerical failure: singular matrix, failed eigen-decomposition, non-finite result.
    #[error("{context}: {message}")]
    Numerical { context: String, message: String },
    /// A time integration that could not reach its end (NaN, step-size underflow, max steps,
    /// Newton failure).
    #[error("solver {solver} failed at t = {t:.6e} s: {message}")]
    Solver {
        solver: String,
        t: f64,
        message: String,
    },
    /// Reading or writing a file.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
    /// Shorthand for [`Error::Numerical`].
    pub fn numerical(context: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Numerical {
            context: context.into(),
            message: message.into(),
        }
    }
    /// Shorthand for [`Error::NotApplicable`].
    pub fn not_applicable(analysis: impl Into<String>, message: impl Into<String>) -> Self {
        Error::NotApplicable {
            analysis: analysis.into(),
            message: message.into(),
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite number > 0, got {value}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub fn require_non_negative(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("must be a finite number >= 0, got {value}"),
        ))
    }
}

/// Checks that every entry of `values` is finite.
pub fn require_finite(field: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            format!("{field}[{i}]"),
            format!("must be finite, got {}", values[i]),
        )),
    }
}
