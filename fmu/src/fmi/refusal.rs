//! How a call fails: the status to return and the message to log.

/// The status of a call, common to FMI 2.0 and 3.0 (`fmi2Status` and `fmi3Status` have these
/// five values with the same codes; each version's exports convert it to their C type).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    Ok = 0,
    /// Things are not quite right, but the computation can continue.
    Warning = 1,
    /// The call was not carried out or its result is not usable.
    Discard = 2,
    /// The call failed; with this FMU the call had no effect (see the crate docs).
    Error = 3,
    /// The model computations are irreparably corrupted for all instances.
    Fatal = 4,
}

/// A call refused: the status to return and the message to log (without the function name,
/// which the generic layer prefixes).
#[derive(Debug)]
pub struct Refusal {
    /// The status returned to the host (`Error`, or `Discard` for a status query the FMU
    /// cannot answer).
    pub status: Status,
    /// Why, for the log.
    pub message: String,
}

impl Refusal {
    /// An error with a message.
    pub fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: Status::Error,
            message: message.into(),
        }
    }

    /// A discard with a message.
    pub fn discard(message: impl Into<String>) -> Self {
        Refusal {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

/// Result of an operation of the generic layer or of the model.
pub type Outcome<T = ()> = Result<T, Refusal>;
