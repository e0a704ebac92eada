//! A minimal native FMI 2.0 importer: loads the FMU's shared library with `dlopen`, as an
//! importer does, and calls it through its C ABI. Used by the memcheck driver (valgrind)
//! and the benchmark. It shares no code with the FMU.

use std::ffi::{c_char, c_int, c_void, CStr, CString};

pub const OK: c_int = 0;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;

pub type Component = *mut c_void;
pub type Status = c_int;
/// The logger as an importer without C varargs declares it (the FMU passes no varargs).
pub type Logger = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger>,
    pub allocate_memory: *mut c_void,
    pub free_memory: *mut c_void,
    pub step_finished: *mut c_void,
    pub component_environment: *mut c_void,
}

macro_rules! functions {
    ($($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 functions, resolved with dlsym.
        #[allow(non_snake_case)]
        pub struct Functions {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl Functions {
            unsafe fn resolve(handle: *mut c_void) -> Result<Self, String> {
                Ok(Functions {
                    $($name: {
                        let name = CString::new(stringify!($name)).unwrap();
                        let sym = libc::dlsym(handle, name.as_ptr());
                        if sym.is_null() {
                            return Err(format!("{} is not exported", stringify!($name)));
                        }
                        std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(sym)
                    },)*
                })
            }
        }
    };
}

functions! {
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(Component, c_int, usize, *const *const c_char) -> Status;
    fmi2Instantiate: fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component;
    fmi2FreeInstance: fn(Component);
    fmi2SetupExperiment: fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    fmi2EnterInitializationMode: fn(Component) -> Status;
    fmi2ExitInitializationMode: fn(Component) -> Status;
    fmi2Terminate: fn(Component) -> Status;
    fmi2Reset: fn(Component) -> Status;
    fmi2GetReal: fn(Component, *const u32, usize, *mut f64) -> Status;
    fmi2GetInteger: fn(Component, *const u32, usize, *mut c_int) -> Status;
    fmi2GetBoolean: fn(Component, *const u32, usize, *mut c_int) -> Status;
    fmi2GetString: fn(Component, *const u32, usize, *mut *const c_char) -> Status;
    fmi2SetReal: fn(Component, *const u32, usize, *const f64) -> Status;
    fmi2SetInteger: fn(Component, *const u32, usize, *const c_int) -> Status;
    fmi2SetBoolean: fn(Component, *const u32, usize, *const c_int) -> Status;
    fmi2SetString: fn(Component, *const u32, usize, *const *const c_char) -> Status;
    fmi2GetFMUstate: fn(Component, *mut *mut c_void) -> Status;
    fmi2SetFMUstate: fn(Component, *mut c_void) -> Status;
    fmi2FreeFMUstate: fn(Component, *mut *mut c_void) -> Status;
    fmi2SerializedFMUstateSize: fn(Component, *mut c_void, *mut usize) -> Status;
    fmi2SerializeFMUstate: fn(Component, *mut c_void, *mut c_char, usize) -> Status;
    fmi2DeSerializeFMUstate: fn(Component, *const c_char, usize, *mut *mut c_void) -> Status;
    fmi2GetDirectionalDerivative: fn(Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> Status;
    fmi2SetRealInputDerivatives: fn(Component, *const u32, usize, *const c_int, *const f64) -> Status;
    fmi2GetRealOutputDerivatives: fn(Component, *const u32, usize, *const c_int, *mut f64) -> Status;
    fmi2DoStep: fn(Component, f64, f64, c_int) -> Status;
    fmi2CancelStep: fn(Component) -> Status;
    fmi2GetStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetRealStatus: fn(Component, c_int, *mut f64) -> Status;
    fmi2GetIntegerStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetBooleanStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetStringStatus: fn(Component, c_int, *mut *const c_char) -> Status;
}

/// A loaded FMU library; closed on drop.
pub struct Library {
    handle: *mut c_void,
    pub f: Functions,
}

impl Library {
    pub fn open(path: &str) -> Result<Self, String> {
        let c_path = CString::new(path).map_err(|e| e.to_string())?;
        // SAFETY: dlopen/dlsym with valid C strings; symbols are cast to their FMI signatures.
        unsafe {
            let handle = libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            if handle.is_null() {
                let err = CStr::from_ptr(libc::dlerror()).to_string_lossy().into_owned();
                return Err(format!("dlopen {path}: {err}"));
            }
            let f = Functions::resolve(handle)?;
            Ok(Library { handle, f })
        }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: the handle came from dlopen and no instance outlives the library.
        unsafe {
            libc::dlclose(self.handle);
        }
    }
}

/// Reads `name="..."` attributes of every ScalarVariable from modelDescription.xml text:
/// (name, valueReference) pairs and the GUID. Enough for a harness; not a general parser.
pub fn scan_model_description(xml: &str) -> (String, Vec<(String, u32)>) {
    let attr = |tag: &str, key: &str| -> Option<String> {
        let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
        let end = tag[start..].find('"')? + start;
        Some(tag[start..end].to_string())
    };
    let guid = xml
        .split("<fmiModelDescription")
        .nth(1)
        .and_then(|t| attr(t.split('>').next().unwrap_or(""), "guid"))
        .unwrap_or_default();
    let vars = xml
        .split("<ScalarVariable")
        .skip(1)
        .filter_map(|t| {
            let tag = t.split('>').next()?;
            Some((attr(tag, "name")?, attr(tag, "valueReference")?.parse().ok()?))
        })
        .collect();
    (guid, vars)
}
