//! How a call fails: the status to return and the message to log.

use crate::fmi2::fmi2Status;

/// A call refused: the status to return and the message to log (without the function name,
/// which the generic layer prefixes).
#[derive(Debug)]
pub struct Refusal {
    /// The status returned to the host (`fmi2Error`, or `fmi2Discard` for a status query
    /// the FMU cannot answer).
    pub status: fmi2Status,
    /// Why, for the log.
    pub message: String,
}

impl Refusal {
    /// An `fmi2Error` with a message.
    pub fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Error,
            message: message.into(),
        }
    }

    /// An `fmi2Discard` with a message.
    pub fn discard(message: impl Into<String>) -> Self {
        Refusal {
            status: fmi2Status::fmi2Discard,
            message: message.into(),
        }
    }
}

/// Result of an operation of the generic layer or of the model.
pub type Outcome<T = ()> = Result<T, Refusal>;
