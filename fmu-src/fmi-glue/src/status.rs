//! What a call returns (fmi2Status, fmi3Status) and why ([`Fault`]): the one enum of
//! errors, mapped to a status in one place ([`Fault::status`]); and where messages go
//! ([`Log`]).

/// fmi2Status (FMI 2.0 section 2.1.3) and fmi3Status (FMI 3.0 section 2.2.3): the same
/// codes, without FMI 2.0's fmi2Pending, which this FMU never returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where an instance's messages go: the importer's logger (`abi::LogSink`, behind the C
/// ABI), or nowhere ([`Silent`]).
pub trait Log {
    fn emit(&self, status: Status, category: &str, message: &str);
}

/// Drops every message (tests of the safe layer).
pub struct Silent;

impl Log for Silent {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

/// Why a call did not return fmi2OK. Refused and Error are both fmi2Error; they differ in
/// what happens to the instance (unchanged, or in the error state). Under FMI 3.0 both
/// enter Terminated (section 2.3.1), from which fmi3Reset or fmi3SetFMUState recover.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The call did its work, and the importer should read why (fmi2Warning), e.g. a
    /// model that asks to terminate.
    Warning(String),
    /// The call was refused before it did anything (wrong state, bad argument, unknown
    /// value reference, unsupported function): fmi2Error, the instance is unchanged.
    Refused(String),
    /// DoStep could not reach the communication point (fmi2Discard).
    Discard(String),
    /// The model cannot go on (fmi2Error): the instance enters the error state, from which
    /// fmi2Reset or fmi2SetFMUstate recover.
    Error(String),
    /// An internal bug (fmi2Fatal): only fmi2FreeInstance is left.
    Fatal(String),
}

impl Fault {
    pub fn status(&self) -> Status {
        match self {
            Fault::Warning(_) => Status::Warning,
            Fault::Refused(_) | Fault::Error(_) => Status::Error,
            Fault::Discard(_) => Status::Discard,
            Fault::Fatal(_) => Status::Fatal,
        }
    }
}
