//! A minimal native FMI 2.0 importer: loads the FMU's shared library as an importer does
//! (`dlopen` on Unix, `LoadLibraryW` on Windows) and calls it through its C ABI. Used by the
//! memcheck driver (valgrind), the benchmark, and the programs the platform tests run under
//! wine and qemu (`fmu-run`, `fmu-bridge`). It shares no code with the FMU.
// an importer's whole job is calling C: unsafe is allowed here, on the workspace's other rules
#![allow(unsafe_code)]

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

/// fmi2EventInfo: five fmi2Boolean, then the next event time.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

macro_rules! functions {
    ($(#[$doc:meta])* $struct:ident; $($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        $(#[$doc])*
        #[allow(non_snake_case)]
        pub struct $struct {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl $struct {
            /// # Safety
            /// `handle` is a live library whose symbols of these names have these types.
            unsafe fn resolve(handle: *mut c_void) -> Result<Self, String> {
                Ok($struct {
                    $($name: {
                        let name = CString::new(stringify!($name)).unwrap();
                        // SAFETY: a live handle (the caller's contract); dlsym only looks up
                        let sym = unsafe { sys::symbol(handle, &name) };
                        if sym.is_null() {
                            return Err(format!("{} is not exported", stringify!($name)));
                        }
                        // SAFETY: the symbol has this function type (the caller's contract)
                        unsafe {
                            std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(sym)
                        }
                    },)*
                })
            }
        }
    };
}

functions! {
    /// The FMI 2.0 functions of both interfaces, resolved with dlsym.
    Functions;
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
    fmi2EnterEventMode: fn(Component) -> Status;
    fmi2NewDiscreteStates: fn(Component, *mut EventInfo) -> Status;
    fmi2EnterContinuousTimeMode: fn(Component) -> Status;
    fmi2CompletedIntegratorStep: fn(Component, c_int, *mut c_int, *mut c_int) -> Status;
    fmi2SetTime: fn(Component, f64) -> Status;
    fmi2SetContinuousStates: fn(Component, *const f64, usize) -> Status;
    fmi2GetDerivatives: fn(Component, *mut f64, usize) -> Status;
    fmi2GetEventIndicators: fn(Component, *mut f64, usize) -> Status;
    fmi2GetContinuousStates: fn(Component, *mut f64, usize) -> Status;
    fmi2GetNominalsOfContinuousStates: fn(Component, *mut f64, usize) -> Status;
}

/// fmi3LogMessageCallback: (instanceEnvironment, status, category, message).
pub type Logger3 = extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

functions! {
    /// The FMI 3.0 functions of a Co-Simulation or Model Exchange run and FMU states,
    /// resolved with dlsym.
    Functions3;
    fmi3InstantiateModelExchange: fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, Option<Logger3>) -> Component;
    fmi3Reset: fn(Component) -> Status;
    fmi3SetFloat64: fn(Component, *const u32, usize, *const f64, usize) -> Status;
    fmi3GetFMUState: fn(Component, *mut *mut c_void) -> Status;
    fmi3SetFMUState: fn(Component, *mut c_void) -> Status;
    fmi3FreeFMUState: fn(Component, *mut *mut c_void) -> Status;
    fmi3SerializedFMUStateSize: fn(Component, *mut c_void, *mut usize) -> Status;
    fmi3SerializeFMUState: fn(Component, *mut c_void, *mut u8, usize) -> Status;
    fmi3DeserializeFMUState: fn(Component, *const u8, usize, *mut *mut c_void) -> Status;
    fmi3UpdateDiscreteStates: fn(Component, *mut bool, *mut bool, *mut bool, *mut bool, *mut bool, *mut f64) -> Status;
    fmi3EnterContinuousTimeMode: fn(Component) -> Status;
    fmi3GetNumberOfContinuousStates: fn(Component, *mut usize) -> Status;
    fmi3SetTime: fn(Component, f64) -> Status;
    fmi3SetContinuousStates: fn(Component, *const f64, usize) -> Status;
    fmi3GetContinuousStates: fn(Component, *mut f64, usize) -> Status;
    fmi3GetContinuousStateDerivatives: fn(Component, *mut f64, usize) -> Status;
    fmi3InstantiateCoSimulation: fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, *const u32, usize, *mut c_void, Option<Logger3>, *mut c_void) -> Component;
    fmi3EnterInitializationMode: fn(Component, bool, f64, f64, bool, f64) -> Status;
    fmi3ExitInitializationMode: fn(Component) -> Status;
    fmi3DoStep: fn(Component, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> Status;
    fmi3GetFloat64: fn(Component, *const u32, usize, *mut f64, usize) -> Status;
    fmi3GetDirectionalDerivative: fn(Component, *const u32, usize, *const u32, usize, *const f64, usize, *mut f64, usize) -> Status;
    fmi3GetAdjointDerivative: fn(Component, *const u32, usize, *const u32, usize, *const f64, usize, *mut f64, usize) -> Status;
    fmi3Terminate: fn(Component) -> Status;
    fmi3FreeInstance: fn(Component);
}

#[cfg(unix)]
mod sys {
    use std::ffi::{c_void, CStr, CString};

    /// # Safety
    /// Loading runs the library's initializers: it must be one whose initializers are sound.
    pub unsafe fn open(path: &str) -> Result<*mut c_void, String> {
        let c_path = CString::new(path).map_err(|e| e.to_string())?;
        // SAFETY: a NUL-terminated path; the initializers are the caller's contract
        let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            // SAFETY: after a failed dlopen, dlerror gives a NUL-terminated message
            let error = unsafe { CStr::from_ptr(libc::dlerror()) };
            return Err(error.to_string_lossy().into_owned());
        }
        Ok(handle)
    }

    /// # Safety
    /// `handle` came from [`open`] and is not closed.
    pub unsafe fn symbol(handle: *mut c_void, name: &CStr) -> *mut c_void {
        // SAFETY: a live handle (the caller's contract) and a NUL-terminated name
        unsafe { libc::dlsym(handle, name.as_ptr()) }
    }

    /// # Safety
    /// `handle` came from [`open`], and nothing of the library is used after.
    pub unsafe fn close(handle: *mut c_void) {
        // SAFETY: the caller's contract
        unsafe { libc::dlclose(handle) };
    }
}

#[cfg(windows)]
mod sys {
    use std::ffi::{c_char, c_void, CStr};

    #[link(name = "kernel32")]
    extern "system" {
        fn LoadLibraryW(name: *const u16) -> *mut c_void;
        fn GetProcAddress(module: *mut c_void, name: *const c_char) -> *mut c_void;
        fn FreeLibrary(module: *mut c_void) -> i32;
        fn GetLastError() -> u32;
    }

    /// # Safety
    /// Loading runs the library's DllMain: it must be one whose initializers are sound.
    pub unsafe fn open(path: &str) -> Result<*mut c_void, String> {
        // LoadLibrary wants backslashes; wine maps an absolute Unix path to drive Z:.
        let wide: Vec<u16> = path.replace('/', "\\").encode_utf16().chain([0]).collect();
        // SAFETY: a NUL-terminated wide path; DllMain is the caller's contract
        let handle = unsafe { LoadLibraryW(wide.as_ptr()) };
        if handle.is_null() {
            // SAFETY: GetLastError has no preconditions
            let error = unsafe { GetLastError() };
            return Err(format!("LoadLibraryW failed, GetLastError = {error}"));
        }
        Ok(handle)
    }

    /// # Safety
    /// `handle` came from [`open`] and is not freed.
    pub unsafe fn symbol(handle: *mut c_void, name: &CStr) -> *mut c_void {
        // SAFETY: a live module (the caller's contract) and a NUL-terminated name
        unsafe { GetProcAddress(handle, name.as_ptr()) }
    }

    /// # Safety
    /// `handle` came from [`open`], and nothing of the library is used after.
    pub unsafe fn close(handle: *mut c_void) {
        // SAFETY: the caller's contract
        unsafe { FreeLibrary(handle) };
    }
}

impl Functions3 {
    /// fmi3InstantiateCoSimulation without event mode, early return or intermediate update,
    /// logging on when there is a logger (NULL when refused).
    ///
    /// # Safety
    /// The functions must be the library's FMI 3.0 ones.
    pub unsafe fn co_simulation(
        &self,
        name: &CStr,
        token: &CStr,
        log: Option<Logger3>,
    ) -> Component {
        let (n, t) = (name.as_ptr(), token.as_ptr());
        let null = std::ptr::null_mut();
        // SAFETY: valid strings, NULL where the standard allows it (the caller's contract)
        unsafe {
            (self.fmi3InstantiateCoSimulation)(
                n,
                t,
                std::ptr::null(),
                false,
                true,
                false,
                false,
                std::ptr::null(),
                0,
                null,
                log,
                null,
            )
        }
    }

    /// fmi3InstantiateModelExchange (NULL when refused).
    ///
    /// # Safety
    /// As for [`Functions3::co_simulation`].
    pub unsafe fn model_exchange(
        &self,
        name: &CStr,
        token: &CStr,
        log: Option<Logger3>,
    ) -> Component {
        let (n, t) = (name.as_ptr(), token.as_ptr());
        // SAFETY: as in co_simulation
        unsafe {
            (self.fmi3InstantiateModelExchange)(
                n,
                t,
                std::ptr::null(),
                false,
                true,
                std::ptr::null_mut(),
                log,
            )
        }
    }
}

/// A loaded FMU library; closed on drop.
pub struct Library {
    handle: *mut c_void,
    pub f: Functions,
}

// SAFETY: the handle and the function pointers are plain addresses; the FMU's functions may
// be called from any thread (each instance from one thread at a time).
unsafe impl Send for Library {}
// SAFETY: as for Send: nothing in it is mutated through a shared reference
unsafe impl Sync for Library {}

impl Library {
    pub fn open(path: &str) -> Result<Self, String> {
        // SAFETY: the library's symbols are cast to the FMI signatures declared above.
        unsafe {
            let handle = sys::open(path).map_err(|e| format!("loading {path}: {e}"))?;
            let f = Functions::resolve(handle)?;
            Ok(Library { handle, f })
        }
    }

    /// The library's FMI 3.0 Co-Simulation functions.
    pub fn fmi3(&self) -> Result<Functions3, String> {
        // SAFETY: the symbols are cast to the FMI 3.0 signatures declared above.
        unsafe { Functions3::resolve(self.handle) }
    }
}

/// A plain shared library (not an FMU): the benchmark's C limit.
#[cfg(unix)]
pub struct Plain {
    handle: *mut c_void,
}

#[cfg(unix)]
impl Plain {
    pub fn open(path: &str) -> Result<Self, String> {
        // SAFETY: loading runs the library's initializers, which a C limit does not have.
        unsafe { sys::open(path).map(|handle| Plain { handle }) }
    }

    /// The address of `name`, or NULL.
    pub fn symbol(&self, name: &std::ffi::CStr) -> *mut c_void {
        // SAFETY: dlsym on a live handle only looks up a name.
        unsafe { sys::symbol(self.handle, name) }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: the handle came from sys::open and no instance outlives the library.
        unsafe { sys::close(self.handle) }
    }
}

/// Reads `name="..."` attributes of every ScalarVariable from modelDescription.xml text:
/// (name, valueReference) pairs and the GUID. Enough for a harness; not a general parser.
pub fn scan_model_description(xml: &str) -> (String, Vec<(String, u32)>) {
    let guid = xml
        .split("<fmiModelDescription")
        .nth(1)
        .and_then(|t| attribute(t.split('>').next().unwrap_or(""), "guid"))
        .unwrap_or_default();
    (guid, scan_variables(xml).into_iter().map(|v| (v.name, v.vr)).collect())
}

/// One ScalarVariable as the harness programs need it.
#[derive(Clone, Debug)]
pub struct Scanned {
    pub name: String,
    pub vr: u32,
    pub causality: String,
    /// "Real", "Integer", "Boolean" or "String": the element inside the ScalarVariable
    pub kind: String,
    /// for a state derivative, the 1-based index of its state (`<Real derivative>`)
    pub derivative: Option<usize>,
}

/// (nx, nz) of a Model Exchange FMU: the state derivatives (in document order, which is
/// how this product's FMUs list `<Derivatives>`) and `numberOfEventIndicators`.
pub fn model_exchange_sizes(xml: &str) -> (usize, usize) {
    let nx = scan_variables(xml).iter().filter(|v| v.derivative.is_some()).count();
    let nz = xml
        .split("<fmiModelDescription")
        .nth(1)
        .and_then(|t| attribute(t.split('>').next().unwrap_or(""), "numberOfEventIndicators"))
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    (nx, nz)
}

/// The value of ` key="..."` in the opening tag `tag` (the text after `<Element`).
fn attribute(tag: &str, key: &str) -> Option<String> {
    let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

/// Every ScalarVariable of a modelDescription.xml text, in document order.
pub fn scan_variables(xml: &str) -> Vec<Scanned> {
    xml.split("<ScalarVariable")
        .skip(1)
        .filter_map(|t| {
            let tag = t.split('>').next()?;
            let body = t.split("</ScalarVariable>").next()?;
            let kind = ["Real", "Integer", "Boolean", "String"]
                .into_iter()
                .find(|k| body.contains(&format!("<{k}")))?;
            let element = body.split(&format!("<{kind}")).nth(1).unwrap_or("");
            let derivative = attribute(element.split('>').next().unwrap_or(""), "derivative")
                .and_then(|d| d.parse().ok());
            Some(Scanned {
                name: attribute(tag, "name")?,
                vr: attribute(tag, "valueReference")?.parse().ok()?,
                causality: attribute(tag, "causality").unwrap_or_else(|| "local".into()),
                kind: kind.into(),
                derivative,
            })
        })
        .collect()
}

/// The instantiationToken and the value references of the Float64 variables but the
/// independent one, in document order, of an FMI 3.0 modelDescription.xml text.
pub fn scan_fmi3(xml: &str) -> (String, Vec<u32>) {
    let token = xml
        .split("<fmiModelDescription")
        .nth(1)
        .and_then(|t| attribute(t.split('>').next().unwrap_or(""), "instantiationToken"))
        .unwrap_or_default();
    let floats = xml
        .split("<Float64 ")
        .skip(1)
        .filter_map(|t| {
            let tag = format!(" {}", t.split('>').next()?);
            let independent = attribute(&tag, "causality").as_deref() == Some("independent");
            (!independent).then(|| attribute(&tag, "valueReference")?.parse().ok())?
        })
        .collect();
    (token, floats)
}

/// (startTime, stopTime, stepSize) of the DefaultExperiment.
pub fn default_experiment(xml: &str) -> Option<(f64, f64, f64)> {
    let tag = xml.split("<DefaultExperiment").nth(1)?.split('>').next()?;
    let get = |k: &str| attribute(tag, k).and_then(|v| v.parse().ok());
    Some((get("startTime").unwrap_or(0.0), get("stopTime")?, get("stepSize")?))
}

/// The `file:` URI of the `resources` folder beside the model description `xml` (FMI 2.0
/// section 2.1.5): `file:///C:/...` on Windows, `file:///tmp/...` elsewhere, with what is
/// not a plain path character percent-encoded.
pub fn resources_uri(xml: &str) -> Result<String, String> {
    use std::fmt::Write as _;
    let xml = std::path::absolute(xml).map_err(|e| e.to_string())?;
    let folder = xml.parent().unwrap_or(&xml).join("resources");
    let path = folder.to_string_lossy().replace('\\', "/");
    let path = if path.starts_with('/') { path } else { format!("/{path}") };
    let mut uri = String::from("file://");
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            uri.push(b as char);
        } else {
            let _ = write!(uri, "%{b:02X}");
        }
    }
    Ok(uri)
}
