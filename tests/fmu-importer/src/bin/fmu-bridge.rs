//! `fmu-bridge <library>`: lets the Python hostile suite (`tests/support/fmi2_raw.py`) call an FMU
//! library built for another platform, run under wine or qemu. It loads the library as an
//! importer does and executes, one by one, the FMI calls it reads from stdin; buffers are
//! copied in and out, the logger's messages travel back with each reply. Calls from different
//! Python threads run on different threads here, so the threading cases keep their meaning.
//!
//! Frames are `u32 length` + payload, little endian. Request: `u64 thread tag`, the function
//! name (`u8` length + bytes), `u8` argument count, then the arguments, each a tag byte:
//! 0 NULL, 1 `i32`, 2 `u64` (an address, a size or a value reference), 3 `f64`,
//! 4 a buffer (`u32` length + bytes; copied back), 5 an array of C strings (`u32` count, then
//! per string `u8` present, `u32` length, bytes; read back), 6 callbacks (`u8` has logger,
//! `u64` slot: the componentEnvironment the FMU sees, which names the importer's logger).
//! Reply: `u64` tag, the return (`u8` kind: 0 none, 1 `i32`, 2 `u64`, 3 string or 4 NULL),
//! every buffer and string array in argument order, then the log messages as
//! `u32` count, per message `u64` slot, `i32` status and three strings (name, category, text).
// a program that loads FMUs and calls them through C: unsafe is allowed, on the workspace's
// other rules
#![allow(unsafe_code)]

use std::cell::RefCell;
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::{Read, Write};
use std::sync::mpsc::{channel, Sender};
use std::sync::{Arc, Mutex};

use fmu_importer::{Callbacks, Library};

/// One log message: slot, status, instance name, category, text.
type Message = (u64, c_int, Vec<u8>, Vec<u8>, Vec<u8>);

thread_local! {
    static MESSAGES: RefCell<Vec<Message>> = const { RefCell::new(Vec::new()) };
}

fn bytes_of(p: *const c_char) -> Vec<u8> {
    if p.is_null() {
        Vec::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings that outlive the call.
        unsafe { CStr::from_ptr(p) }.to_bytes().to_vec()
    }
}

extern "C" fn logger(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let m = (env as usize as u64, status, bytes_of(name), bytes_of(category), bytes_of(message));
    MESSAGES.with(|all| all.borrow_mut().push(m));
}

enum Arg {
    Null,
    Int(i32),
    Word(u64),
    Real(f64),
    /// 8-byte aligned storage and the length in bytes
    Buffer(Vec<u64>, usize),
    /// the strings and the pointer array the FMU receives (it may write into it)
    Strings(Vec<Option<CString>>, Vec<*const c_char>),
    Callbacks(&'static Callbacks),
}

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> &[u8] {
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        head
    }
    fn u8(&mut self) -> u8 {
        self.take(1)[0]
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take(8).try_into().unwrap())
    }
    fn bytes(&mut self) -> Vec<u8> {
        let n = self.u32() as usize;
        self.take(n).to_vec()
    }
}

fn put_bytes(out: &mut Vec<u8>, b: &[u8]) {
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b);
}

fn read_arg(r: &mut Reader) -> Arg {
    match r.u8() {
        0 => Arg::Null,
        1 => Arg::Int(r.u32() as i32),
        2 => Arg::Word(r.u64()),
        3 => Arg::Real(f64::from_bits(r.u64())),
        4 => {
            let b = r.bytes();
            let mut words = vec![0u64; b.len().div_ceil(8) + 1];
            // SAFETY: words holds at least b.len() bytes.
            unsafe {
                std::ptr::copy_nonoverlapping(b.as_ptr(), words.as_mut_ptr().cast(), b.len())
            };
            Arg::Buffer(words, b.len())
        }
        5 => {
            let n = r.u32() as usize;
            let strings: Vec<Option<CString>> = (0..n)
                .map(|_| (r.u8() == 1).then(|| CString::new(r.bytes()).unwrap_or_default()))
                .collect();
            let ptrs = strings
                .iter()
                .map(|s| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()))
                .collect();
            Arg::Strings(strings, ptrs)
        }
        6 => {
            let has_logger = r.u8() == 1;
            let slot = r.u64();
            // The FMU may keep the pointer until fmi2FreeInstance: leaked on purpose.
            Arg::Callbacks(Box::leak(Box::new(Callbacks {
                logger: if has_logger { Some(logger) } else { None },
                allocate_memory: std::ptr::null_mut(),
                free_memory: std::ptr::null_mut(),
                step_finished: std::ptr::null_mut(),
                component_environment: slot as usize as *mut c_void,
            })))
        }
        t => panic!("unknown argument tag {t}"),
    }
}

impl Arg {
    fn ptr<T>(&mut self) -> *mut T {
        match self {
            Arg::Null => std::ptr::null_mut(),
            Arg::Word(a) => *a as usize as *mut T,
            Arg::Buffer(words, _) => words.as_mut_ptr().cast(),
            Arg::Strings(_, ptrs) => ptrs.as_mut_ptr().cast(),
            Arg::Callbacks(c) => *c as *const Callbacks as *mut T,
            Arg::Int(_) | Arg::Real(_) => panic!("a number where a pointer belongs"),
        }
    }
    fn int(&self) -> c_int {
        match self {
            Arg::Int(v) => *v,
            Arg::Word(v) => *v as c_int,
            _ => panic!("not an integer"),
        }
    }
    fn size(&self) -> usize {
        match self {
            Arg::Word(v) => *v as usize,
            Arg::Int(v) => *v as usize,
            _ => panic!("not a size"),
        }
    }
    fn real(&self) -> f64 {
        match self {
            Arg::Real(v) => *v,
            _ => panic!("not a real"),
        }
    }
    /// What goes back to the caller: buffers and string arrays.
    fn write_back(&self, out: &mut Vec<u8>) {
        match self {
            Arg::Buffer(words, n) => {
                // SAFETY: words holds at least n bytes.
                let b = unsafe { std::slice::from_raw_parts(words.as_ptr().cast::<u8>(), *n) };
                put_bytes(out, b);
            }
            Arg::Strings(strings, ptrs) => {
                out.extend((ptrs.len() as u32).to_le_bytes());
                for (s, p) in strings.iter().zip(ptrs) {
                    let ours = s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
                    if p.is_null() {
                        out.push(0);
                    } else if *p == ours {
                        out.push(1);
                        put_bytes(out, s.as_ref().unwrap().as_bytes());
                    } else {
                        out.push(1);
                        put_bytes(out, &bytes_of(*p));
                    }
                }
            }
            _ => {}
        }
    }
}

enum Return {
    None,
    Status(c_int),
    Pointer(*mut c_void),
    Text(*const c_char),
}

/// Calls `name` with the arguments; the signatures are the importer's table.
///
/// # Safety
/// The arguments are whatever the Python side sent: that is the point of the hostile suite.
unsafe fn dispatch(lib: &Library, name: &str, a: &mut [Arg]) -> Return {
    // SAFETY: dispatch's contract (its # Safety), which its caller keeps
    unsafe {
        use Return::{Pointer, Status};
        let f = &lib.f;
        match name {
            "fmi2GetTypesPlatform" => Return::Text((f.fmi2GetTypesPlatform)()),
            "fmi2GetVersion" => Return::Text((f.fmi2GetVersion)()),
            "fmi2SetDebugLogging" => {
                Status((f.fmi2SetDebugLogging)(a[0].ptr(), a[1].int(), a[2].size(), a[3].ptr()))
            }
            "fmi2Instantiate" => Pointer((f.fmi2Instantiate)(
                a[0].ptr(),
                a[1].int(),
                a[2].ptr(),
                a[3].ptr(),
                a[4].ptr(),
                a[5].int(),
                a[6].int(),
            )),
            "fmi2FreeInstance" => {
                (f.fmi2FreeInstance)(a[0].ptr());
                Return::None
            }
            "fmi2SetupExperiment" => Status((f.fmi2SetupExperiment)(
                a[0].ptr(),
                a[1].int(),
                a[2].real(),
                a[3].real(),
                a[4].int(),
                a[5].real(),
            )),
            "fmi2EnterInitializationMode" => Status((f.fmi2EnterInitializationMode)(a[0].ptr())),
            "fmi2ExitInitializationMode" => Status((f.fmi2ExitInitializationMode)(a[0].ptr())),
            "fmi2Terminate" => Status((f.fmi2Terminate)(a[0].ptr())),
            "fmi2Reset" => Status((f.fmi2Reset)(a[0].ptr())),
            "fmi2CancelStep" => Status((f.fmi2CancelStep)(a[0].ptr())),
            "fmi2GetReal" => {
                Status((f.fmi2GetReal)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2GetInteger" => {
                Status((f.fmi2GetInteger)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2GetBoolean" => {
                Status((f.fmi2GetBoolean)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2GetString" => {
                Status((f.fmi2GetString)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2SetReal" => {
                Status((f.fmi2SetReal)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2SetInteger" => {
                Status((f.fmi2SetInteger)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2SetBoolean" => {
                Status((f.fmi2SetBoolean)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2SetString" => {
                Status((f.fmi2SetString)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2GetFMUstate" => Status((f.fmi2GetFMUstate)(a[0].ptr(), a[1].ptr())),
            "fmi2SetFMUstate" => Status((f.fmi2SetFMUstate)(a[0].ptr(), a[1].ptr())),
            "fmi2FreeFMUstate" => Status((f.fmi2FreeFMUstate)(a[0].ptr(), a[1].ptr())),
            "fmi2SerializedFMUstateSize" => {
                Status((f.fmi2SerializedFMUstateSize)(a[0].ptr(), a[1].ptr(), a[2].ptr()))
            }
            "fmi2SerializeFMUstate" => {
                Status((f.fmi2SerializeFMUstate)(a[0].ptr(), a[1].ptr(), a[2].ptr(), a[3].size()))
            }
            "fmi2DeSerializeFMUstate" => {
                Status((f.fmi2DeSerializeFMUstate)(a[0].ptr(), a[1].ptr(), a[2].size(), a[3].ptr()))
            }
            "fmi2GetDirectionalDerivative" => Status((f.fmi2GetDirectionalDerivative)(
                a[0].ptr(),
                a[1].ptr(),
                a[2].size(),
                a[3].ptr(),
                a[4].size(),
                a[5].ptr(),
                a[6].ptr(),
            )),
            "fmi2SetRealInputDerivatives" => Status((f.fmi2SetRealInputDerivatives)(
                a[0].ptr(),
                a[1].ptr(),
                a[2].size(),
                a[3].ptr(),
                a[4].ptr(),
            )),
            "fmi2GetRealOutputDerivatives" => Status((f.fmi2GetRealOutputDerivatives)(
                a[0].ptr(),
                a[1].ptr(),
                a[2].size(),
                a[3].ptr(),
                a[4].ptr(),
            )),
            "fmi2DoStep" => {
                Status((f.fmi2DoStep)(a[0].ptr(), a[1].real(), a[2].real(), a[3].int()))
            }
            "fmi2GetStatus" => Status((f.fmi2GetStatus)(a[0].ptr(), a[1].int(), a[2].ptr())),
            "fmi2GetRealStatus" => {
                Status((f.fmi2GetRealStatus)(a[0].ptr(), a[1].int(), a[2].ptr()))
            }
            "fmi2GetIntegerStatus" => {
                Status((f.fmi2GetIntegerStatus)(a[0].ptr(), a[1].int(), a[2].ptr()))
            }
            "fmi2GetBooleanStatus" => {
                Status((f.fmi2GetBooleanStatus)(a[0].ptr(), a[1].int(), a[2].ptr()))
            }
            "fmi2GetStringStatus" => {
                Status((f.fmi2GetStringStatus)(a[0].ptr(), a[1].int(), a[2].ptr()))
            }
            "fmi2EnterEventMode" => Status((f.fmi2EnterEventMode)(a[0].ptr())),
            "fmi2NewDiscreteStates" => Status((f.fmi2NewDiscreteStates)(a[0].ptr(), a[1].ptr())),
            "fmi2EnterContinuousTimeMode" => Status((f.fmi2EnterContinuousTimeMode)(a[0].ptr())),
            "fmi2CompletedIntegratorStep" => Status((f.fmi2CompletedIntegratorStep)(
                a[0].ptr(),
                a[1].int(),
                a[2].ptr(),
                a[3].ptr(),
            )),
            "fmi2SetTime" => Status((f.fmi2SetTime)(a[0].ptr(), a[1].real())),
            "fmi2SetContinuousStates" => {
                Status((f.fmi2SetContinuousStates)(a[0].ptr(), a[1].ptr(), a[2].size()))
            }
            "fmi2GetDerivatives" => {
                Status((f.fmi2GetDerivatives)(a[0].ptr(), a[1].ptr(), a[2].size()))
            }
            "fmi2GetEventIndicators" => {
                Status((f.fmi2GetEventIndicators)(a[0].ptr(), a[1].ptr(), a[2].size()))
            }
            "fmi2GetContinuousStates" => {
                Status((f.fmi2GetContinuousStates)(a[0].ptr(), a[1].ptr(), a[2].size()))
            }
            "fmi2GetNominalsOfContinuousStates" => {
                Status((f.fmi2GetNominalsOfContinuousStates)(a[0].ptr(), a[1].ptr(), a[2].size()))
            }
            other => panic!("unknown function {other}"),
        }
    }
}

/// Executes one request; returns the reply payload.
fn serve(lib: &Library, payload: &[u8]) -> Vec<u8> {
    let mut r = Reader(payload);
    let tag = r.u64();
    let n = r.u8() as usize;
    let name = String::from_utf8(r.take(n).to_vec()).expect("function name");
    let count = r.u8();
    let mut args: Vec<Arg> = (0..count).map(|_| read_arg(&mut r)).collect();
    MESSAGES.with(|m| m.borrow_mut().clear());
    // SAFETY: see dispatch; a crash here ends the bridge, which the Python side reports.
    let ret = unsafe { dispatch(lib, &name, &mut args) };
    let mut out = Vec::new();
    out.extend(tag.to_le_bytes());
    match ret {
        Return::None => out.push(0),
        Return::Status(s) => {
            out.push(1);
            out.extend(s.to_le_bytes());
        }
        Return::Pointer(p) => {
            out.push(2);
            out.extend((p as usize as u64).to_le_bytes());
        }
        Return::Text(p) if p.is_null() => out.push(4),
        Return::Text(p) => {
            out.push(3);
            put_bytes(&mut out, &bytes_of(p));
        }
    }
    for a in &args {
        a.write_back(&mut out);
    }
    MESSAGES.with(|all| {
        let all = all.borrow();
        out.extend((all.len() as u32).to_le_bytes());
        for (slot, status, name, category, message) in all.iter() {
            out.extend(slot.to_le_bytes());
            out.extend(status.to_le_bytes());
            for s in [name, category, message] {
                put_bytes(&mut out, s);
            }
        }
    });
    out
}

fn send(out: &Mutex<std::io::Stdout>, reply: &[u8]) {
    let mut out = out.lock().unwrap();
    out.write_all(&(reply.len() as u32).to_le_bytes()).unwrap();
    out.write_all(reply).unwrap();
    out.flush().unwrap();
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 2 {
        eprintln!("usage: fmu-bridge <library>");
        std::process::exit(2);
    }
    // A malformed request is the test's bug: end the bridge loudly rather than hang a caller.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("fmu-bridge: {info}");
        std::process::exit(3)
    }));
    let lib = Arc::new(Library::open(&args[1]).unwrap_or_else(|e| {
        eprintln!("fmu-bridge: {e}");
        std::process::exit(2)
    }));
    let stdout = Arc::new(Mutex::new(std::io::stdout()));
    let mut workers: HashMap<u64, Sender<Vec<u8>>> = HashMap::new();
    let mut threads = Vec::new();
    let mut input = std::io::stdin().lock();
    let mut len = [0u8; 4];
    while input.read_exact(&mut len).is_ok() {
        let mut payload = vec![0u8; u32::from_le_bytes(len) as usize];
        input.read_exact(&mut payload).expect("a whole frame");
        let tag = u64::from_le_bytes(payload[..8].try_into().unwrap());
        let worker = workers.entry(tag).or_insert_with(|| {
            let (tx, rx) = channel::<Vec<u8>>();
            let (lib, stdout) = (lib.clone(), stdout.clone());
            threads.push(std::thread::spawn(move || {
                for request in rx {
                    send(&stdout, &serve(&lib, &request));
                }
            }));
            tx
        });
        worker.send(payload).expect("worker alive");
    }
    drop(workers);
    for t in threads {
        let _ = t.join();
    }
}
