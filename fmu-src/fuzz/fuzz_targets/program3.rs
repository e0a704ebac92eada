// The FMI 3.0 program of every fuzz target (included after program.rs, which picks it by the
// first byte): random call sequences and values on the FMU's FMI 3.0 C ABI, both interfaces
// (any order, any value, NULL pointers, wrong counts, forged Boolean bytes, corrupted
// FMU-state buffers, made-up fmi3FMUState and fmi3Instance values, FMI 2.0 calls on the same
// library in between). It fails if a call crashes, if any call returns fmi3Fatal (a caught
// panic: a bug), or if a successful step or derivative evaluation leaves a value that is not
// finite.

fn fmi3_program(data: &[u8]) {
    let mut input = Input(data);
    let token = CString::new(M::INFO.guid).unwrap();
    let name = CString::new("fuzz3").unwrap();
    let n_vars = M::VARIABLES.len() as u32;
    let outputs: Vec<u32> = (0..n_vars)
        .filter(|vr| M::VARIABLES[*vr as usize].causality == model_description::Causality::Output)
        .collect();
    let nx = states_and_derivatives(M::VARIABLES).len();
    let first = input.byte();
    let cs = first & 1 == 1;
    let (event_mode, early) = (first & 4 != 0, first & 8 != 0);
    unsafe {
        let instantiate = |logging: u8| {
            if cs {
                fmi3::fmi3InstantiateCoSimulation(name.as_ptr(), token.as_ptr(), null(), 0, logging, event_mode as u8, early as u8, null(), 0, null_mut(), None, None)
            } else {
                fmi3::fmi3InstantiateModelExchange(name.as_ptr(), token.as_ptr(), null(), 0, logging, null_mut(), None)
            }
        };
        let mut c = instantiate(first >> 4 & 1);
        assert!(!c.is_null());
        let mut states: Vec<*mut c_void> = Vec::new();
        let mut t = 0.0;
        for _ in 0..64 {
            if input.0.is_empty() {
                break;
            }
            match input.byte() % 30 {
                0 => check(fmi3::fmi3EnterInitializationMode(c, input.byte() & 1, input.f64(), input.f64(), input.byte() & 1, input.f64())),
                1 => check(fmi3::fmi3ExitInitializationMode(c)),
                2 => check(fmi3::fmi3EnterStepMode(c)),
                3..=5 => {
                    let h = input.f64();
                    let at = if input.byte() % 4 == 0 { input.f64() } else { t };
                    let (mut event, mut stop, mut early_return, mut last) = (9u8, 9u8, 9u8, f64::NAN);
                    let status = fmi3::fmi3DoStep(c, at, h, 1, &mut event, &mut stop, &mut early_return, &mut last);
                    check(status);
                    if status <= 2 {
                        assert!(event <= 1 && stop <= 1 && early_return <= 1, "flags {event} {stop} {early_return}");
                        assert!(last.is_finite(), "lastSuccessfulTime {last}");
                        assert!(early_return == 0 || early, "an early return that was not allowed");
                        t = last;
                    }
                    if status == 0 {
                        let mut v = vec![0.0; outputs.len()];
                        check(fmi3::fmi3GetFloat64(c, outputs.as_ptr(), outputs.len(), v.as_mut_ptr(), v.len()));
                        assert!(v.iter().all(|x| x.is_finite()), "a non-finite output after a step: {v:?}");
                    }
                }
                6 | 7 => {
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let x = input.f64();
                    let n_values = if input.byte() % 8 == 0 { 2 } else { 1 };
                    check(fmi3::fmi3SetFloat64(c, &vr, 1, &x, n_values));
                }
                8 => {
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let mut x = [0.0; 2];
                    check(fmi3::fmi3GetFloat64(c, &vr, 1, x.as_mut_ptr(), 1 + (input.byte() % 2) as usize));
                }
                9 => {
                    // Int32, Boolean (forged bytes), and a type this FMU has none of
                    let vr = input.byte() as u32 % (n_vars + 2);
                    let k = input.byte() as i32 - 128;
                    let b = input.byte();
                    match input.byte() % 4 {
                        0 => check(fmi3::fmi3SetInt32(c, &vr, 1, &k, 1)),
                        1 => check(fmi3::fmi3SetBoolean(c, &vr, 1, &b, 1)),
                        2 => {
                            let mut out = 7u8;
                            check(fmi3::fmi3GetBoolean(c, &vr, 1, &mut out, 1));
                            assert!(out <= 1 || out == 7, "a Boolean byte {out}");
                        }
                        _ => {
                            let mut x = 0u64;
                            check(fmi3::fmi3GetUInt64(c, &vr, 1, &mut x, 1));
                        }
                    }
                }
                10 => check(fmi3::fmi3Terminate(c)),
                11 => {
                    check(fmi3::fmi3Reset(c));
                    t = 0.0;
                }
                12 => {
                    let mut s = null_mut();
                    check(fmi3::fmi3GetFMUState(c, &mut s));
                    if !s.is_null() {
                        states.push(s);
                    }
                }
                13 => {
                    if let Some(s) = states.get(input.byte() as usize % (states.len() + 1)) {
                        check(fmi3::fmi3SetFMUState(c, *s));
                        let time = n_vars;
                        let mut now = 0.0;
                        if fmi3::fmi3GetFloat64(c, &time, 1, &mut now, 1) == 0 {
                            t = now;
                        }
                    } else {
                        check(fmi3::fmi3SetFMUState(c, null_mut()));
                    }
                }
                14 => {
                    if let Some(mut s) = states.pop() {
                        check(fmi3::fmi3FreeFMUState(c, &mut s));
                    }
                }
                15 => {
                    // serialize, corrupt or truncate, deserialize
                    if let Some(s) = states.last() {
                        let mut size = 0usize;
                        check(fmi3::fmi3SerializedFMUStateSize(c, *s, &mut size));
                        let mut buf = vec![0u8; size];
                        check(fmi3::fmi3SerializeFMUState(c, *s, buf.as_mut_ptr(), size));
                        let cut = mangle(&mut input, &mut buf);
                        let mut out = null_mut();
                        check(fmi3::fmi3DeserializeFMUState(c, buf.as_ptr(), cut, &mut out));
                        if !out.is_null() {
                            states.push(out);
                        }
                    }
                }
                16 => {
                    let cats = [c"logEvents".as_ptr(), c"bogus".as_ptr(), null()];
                    let n = input.byte() as usize % 4;
                    check(fmi3::fmi3SetDebugLogging(c, input.byte() & 1, n, cats.as_ptr()));
                }
                17 => {
                    // NULL arrays with non-zero counts
                    check(fmi3::fmi3GetFloat64(c, null(), 3, null_mut(), 3));
                    check(fmi3::fmi3SetFloat64(c, null(), 2, null(), 2));
                    check(fmi3::fmi3GetFMUState(c, null_mut()));
                    check(fmi3::fmi3DoStep(c, t, 0.01, 1, null_mut(), null_mut(), null_mut(), null_mut()));
                }
                18 => {
                    // a made-up fmi3FMUState: never dereferenced, refused
                    let bits = u64::from_le_bytes(std::array::from_fn(|_| input.byte()));
                    let mut made_up = bits as usize as *mut c_void;
                    check(fmi3::fmi3SetFMUState(c, made_up));
                    let mut size = 0usize;
                    check(fmi3::fmi3SerializedFMUStateSize(c, made_up, &mut size));
                    check(fmi3::fmi3FreeFMUState(c, &mut made_up));
                }
                19 => check(fmi3::fmi3EnterEventMode(c)),
                20 => {
                    let mut flags = [9u8; 5];
                    let mut next = 0.0;
                    let [a, b, d, e, f] = &mut flags;
                    check(fmi3::fmi3UpdateDiscreteStates(c, a, b, d, e, f, &mut next));
                    check(fmi3::fmi3EvaluateDiscreteStates(c));
                }
                21 => check(fmi3::fmi3EnterContinuousTimeMode(c)),
                22 => check(fmi3::fmi3SetTime(c, input.f64())),
                23 | 24 => {
                    let mut x = vec![0.0; nx + 1];
                    let _ = fmi3::fmi3GetContinuousStates(c, x.as_mut_ptr(), nx);
                    let k = input.byte() as usize % (nx + 1);
                    x[k.min(nx - 1)] += input.f64();
                    let n = if input.byte() % 8 == 0 { k } else { nx };
                    check(fmi3::fmi3SetContinuousStates(c, x.as_ptr(), n));
                }
                25 => {
                    let mut dx = vec![0.0; nx];
                    let status = fmi3::fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), nx);
                    check(status);
                    if status == 0 {
                        assert!(dx.iter().all(|d| d.is_finite()), "a non-finite derivative: {dx:?}");
                    }
                    let mut z = [0.0; 2];
                    check(fmi3::fmi3GetEventIndicators(c, z.as_mut_ptr(), input.byte() as usize % 3));
                    let mut n = 0usize;
                    check(fmi3::fmi3GetNumberOfContinuousStates(c, &mut n));
                }
                26 => {
                    let (mut event, mut stop) = (0u8, 0u8);
                    check(fmi3::fmi3CompletedIntegratorStep(c, 1, &mut event, &mut stop));
                    check(fmi3::fmi3GetOutputDerivatives(c, &0, 1, &1, null_mut(), 1));
                    check(fmi3::fmi3ActivateModelPartition(c, 0, t));
                }
                27 => {
                    // a made-up fmi3Instance: a handle, never read, refused
                    let bits = u64::from_le_bytes(std::array::from_fn(|_| input.byte()));
                    let other = bits as usize as *mut c_void;
                    if other != c {
                        let mut x = 0.0;
                        check(fmi3::fmi3GetFloat64(other, &0, 1, &mut x, 1));
                        fmi3::fmi3FreeInstance(other);
                    }
                }
                28 => {
                    // the same library's FMI 2.0 functions on this FMI 3.0 instance: the
                    // handle is valid; those FMI 3.0 lacks (fmi2DoStep) are refused
                    let mut x = 0.0;
                    check(fmi::fmi2GetReal(c, &0, 1, &mut x));
                    check(fmi::fmi2DoStep(c, t, 0.01, 1));
                }
                _ => {
                    fmi3::fmi3FreeInstance(c);
                    c = instantiate(input.byte() & 1);
                    t = 0.0;
                }
            }
        }
        for mut s in states {
            check(fmi3::fmi3FreeFMUState(c, &mut s));
        }
        fmi3::fmi3FreeInstance(c);
    }
}
