//! Where a result becomes a status: [`Instance::finish`] logs a [`Fault`]'s message and
//! moves the instance to the error, terminated or fatal state the standard asks for.

use super::{Instance, EVENTS};
use crate::state::{Func, Standard, State};
use crate::status::{Fault, Status};
use crate::{Model, LOG_CATEGORIES};

impl<M: Model> Instance<M> {
    /// Maps a result to fmi2Status, logs its message and moves to the error or fatal state.
    #[inline]
    pub fn finish(&mut self, func: Func, result: Result<(), Fault>) -> Status {
        match result {
            Ok(()) => Status::Ok,
            Err(fault) => self.fail(func, fault),
        }
    }

    #[cold]
    #[inline(never)]
    fn fail(&mut self, func: Func, fault: Fault) -> Status {
        let status = fault.status();
        let (Fault::Warning(msg)
        | Fault::Refused(msg)
        | Fault::Discard(msg)
        | Fault::Error(msg)
        | Fault::Fatal(msg)) = &fault;
        self.log(status, &format!("{}: {msg}", func.name(self.fmu.standard)));
        let fmi3 = self.fmu.standard == Standard::Fmi3;
        match fault {
            _ if self.fmu.state == State::Fatal => {}
            Fault::Fatal(_) => self.fmu.state = State::Fatal,
            // FMI 3.0 section 2.3.1: any fmi3Error enters Terminated; its getters then show
            // the values as they are, for debugging
            Fault::Error(_) | Fault::Refused(_) if fmi3 => {
                self.fmu.state = State::Terminated;
                self.fmu.dirty = false;
            }
            Fault::Error(_) => self.fmu.state = State::Error,
            _ => {}
        }
        status
    }

    /// A warning of `func` logged as [`Instance::finish`] logs a [`Fault::Warning`], where
    /// the call returns another first.
    pub(super) fn warning(&self, func: Func, msg: &str) {
        self.log(Status::Warning, &format!("{}: {msg}", func.name(self.fmu.standard)));
    }

    /// A panic caught at the C boundary: the instance can only be freed now.
    pub fn panicked(&mut self, func: Func, what: &str) -> Status {
        self.fmu.state = State::Fatal;
        let name = func.name(self.fmu.standard);
        let msg = format!("{name}: internal error (panic: {what}); the instance is unusable");
        self.log(Status::Fatal, &msg);
        Status::Fatal
    }

    /// FMI 2.0 logs errors always; FMI 3.0 only in the enabled categories (loggingOn false:
    /// no call at all, section 2.3.1).
    fn log(&self, status: Status, msg: &str) {
        let category = match status {
            Status::Ok => EVENTS,
            s => s as usize - 1,
        };
        let always = status >= Status::Error && self.fmu.standard == Standard::Fmi2;
        if always || self.categories & (1 << category) != 0 {
            self.log.emit(status, LOG_CATEGORIES[category].0, msg);
        }
    }

    pub(super) fn event(&self, msg: impl FnOnce() -> String) {
        if self.categories & (1 << EVENTS) != 0 {
            self.log.emit(Status::Ok, LOG_CATEGORIES[EVENTS].0, &msg());
        }
    }
}
