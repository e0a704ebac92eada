//! The importer's logger: FMI 2.0's variadic fmi2CallbackLogger or FMI 3.0's
//! fmi3LogMessageCallback.

use std::ffi::{c_char, c_int, c_void, CString};

use super::pointers::c_string;
use crate::status::{Log, Status};

/// fmi2CallbackLogger: (env, instanceName, status, category, message, ...).
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// fmi3LogMessageCallback: (instanceEnvironment, status, category, message), FMI 3.0
/// section 2.3.1.
pub type LogMessageFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The importer's logger and its environment pointer (FMI 2.0: also a copy of the
/// instance name; FMI 3.0: whether loggingOn allows any call).
#[derive(Clone)]
pub enum LogSink {
    Fmi2 { logger: Option<LoggerFn>, env: *mut c_void, name: CString },
    Fmi3 { logger: Option<LogMessageFn>, env: *mut c_void, logging_on: bool },
}

impl Log for LogSink {
    /// Sends one message. FMI 2.0: `%` is doubled because the message is the logger's
    /// format string; FMI 3.0: `#` is doubled, its escape character (`#vr#` names a
    /// variable).
    fn emit(&self, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let status = status as c_int;
        match self {
            LogSink::Fmi2 { logger: Some(logger), env, name } => {
                let message = c_string(&message.replace('%', "%%"));
                // SAFETY: the importer promised a valid logger; every string is
                // NUL-terminated and outlives the call.
                unsafe { logger(*env, name.as_ptr(), status, category.as_ptr(), message.as_ptr()) }
            }
            LogSink::Fmi3 { logger: Some(logger), env, .. } => {
                let message = c_string(&message.replace('#', "##"));
                // SAFETY: as above
                unsafe { logger(*env, status, category.as_ptr(), message.as_ptr()) }
            }
            _ => {}
        }
    }
}

impl LogSink {
    /// For messages outside an instance's own logging (a refused overlapping call): FMI
    /// 3.0 calls no logger when loggingOn was false.
    pub(super) fn emit_outside(&self, status: Status, category: &str, message: &str) {
        if !matches!(self, LogSink::Fmi3 { logging_on: false, .. }) {
            self.emit(status, category, message);
        }
    }
}
