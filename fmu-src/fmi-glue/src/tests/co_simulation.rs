//! Co-Simulation steps, Get and Set, and what a refused call leaves (FMI 2.0 sections 2.1.7, 4.2).

use super::*;

#[test]
fn co_simulation_steps_follow_the_exact_solution() {
    let mut i = initialized(Interface::CoSimulation);
    i.do_step(0.0, 0.5).unwrap();
    assert!((real(&mut i, "x") - (-0.5f64).exp()).abs() < 1e-15);
    assert!((real(&mut i, "der(x)") + (-0.5f64).exp()).abs() < 1e-15);
}

/// fmi2SetBoolean stores any nonzero fmi2Boolean as fmi2True, fmi2GetBoolean reads 1
/// or 0, the tunable Boolean takes effect in the next step, and a Boolean is neither a
/// Real nor an Integer.
#[test]
fn a_tunable_boolean_is_read_as_zero_or_one_and_takes_effect() {
    let mut i = initialized(Interface::CoSimulation);
    let mut b = [7];
    i.get_boolean(&[vr("held")], &mut b).unwrap();
    assert_eq!(b, [0], "the start value false");
    i.set_boolean(&[vr("held")], &[-5]).unwrap();
    i.get_boolean(&[vr("held")], &mut b).unwrap();
    assert_eq!(b, [1], "nonzero is fmi2True");
    i.do_step(0.0, 0.5).unwrap();
    assert_eq!(real(&mut i, "x"), 1.0, "held");
    assert_eq!(real(&mut i, "der(x)"), 0.0);
    i.set_boolean(&[vr("held")], &[0]).unwrap();
    i.do_step(0.5, 0.5).unwrap();
    assert!((real(&mut i, "x") - (-0.5f64).exp()).abs() < 1e-15);
    let r = i.get_boolean(&[vr("k")], &mut b);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("is Real k, not Boolean")));
    let r = i.set_integer(&[vr("held")], &[1]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("is Boolean held, not Integer")));
    let r = i.get_real(&[vr("held")], &mut [0.0]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not Real")));
}

#[test]
fn refused_calls_change_nothing() {
    let mut i = initialized(Interface::CoSimulation);
    i.do_step(0.0, 0.1).unwrap();
    let before = real(&mut i, "x");
    assert!(matches!(i.enter_initialization_mode(), Err(Fault::Refused(_))));
    assert!(matches!(i.do_step(0.2, 0.1), Err(Fault::Refused(_))), "t off the FMU time");
    assert!(matches!(i.do_step(0.1, -0.1), Err(Fault::Refused(_))));
    assert!(matches!(i.do_step(0.1, f64::NAN), Err(Fault::Refused(_))));
    assert!(matches!(i.do_step(0.1, 2.0), Err(Fault::Refused(_))), "past the stop time");
    let r = i.set_real(&[vr("k"), vr("k")], &[0.5, f64::NAN]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("k = NaN")));
    assert!(matches!(i.set_real(&[vr("x0")], &[1.0]), Err(Fault::Refused(_))), "fixed");
    assert!(matches!(i.set_real(&[vr("x")], &[1.0]), Err(Fault::Refused(_))), "output");
    assert!(matches!(i.set_time(0.3), Err(Fault::Refused(m)) if m.contains("ModelExchange")));
    assert_eq!(i.state(), State::StepComplete);
    assert_eq!(real(&mut i, "x"), before);
    assert_eq!(real(&mut i, "k"), 1.0, "the refused SetReal applied nothing");
    i.do_step(0.1, 0.1).unwrap();
}

#[test]
fn a_tunable_parameter_the_model_refuses_is_rolled_back() {
    let mut i = initialized(Interface::CoSimulation);
    i.set_real(&[vr("k")], &[2.0]).unwrap();
    let r = i.set_real(&[vr("k")], &[-1.0]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not applied")));
    assert_eq!(real(&mut i, "k"), 2.0);
    assert_eq!(i.state(), State::StepComplete);
}

#[test]
fn importer_time_accumulation_is_accepted() {
    let mut i = initialized(Interface::CoSimulation);
    let mut t = 0.0;
    for _ in 0..100 {
        i.do_step(t, 0.01).unwrap();
        t += 0.01;
    }
    assert!(i.require(Func::Fmi2DoStep).is_ok());
}

/// Whatever a model computes, no value the importer reads after fmi2OK is infinite or
/// NaN: der(x) = -k x0 overflows and initialization is refused, naming it.
#[test]
fn a_model_value_that_overflows_is_refused_naming_the_variable() {
    let mut i = instance(Interface::CoSimulation);
    i.set_real(&[vr("k"), vr("x0")], &[1e300, 1e10]).unwrap();
    i.enter_initialization_mode().unwrap();
    let r = i.exit_initialization_mode();
    assert!(matches!(r, Err(Fault::Error(m)) if m.contains("der(x) = -inf is not finite")));
    i.reset().unwrap();
    i.set_real(&[vr("x0")], &[10.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let r = i.set_real(&[vr("k")], &[1e308]);
    let rolled_back = "der(x) = -inf is not finite (the model overflowed); the values were not";
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains(rolled_back)));
    assert_eq!(real(&mut i, "k"), 1.0);
}

/// The one-copy-per-run path of fmi2GetReal answers exactly like reading one by one,
/// and a run into a Boolean or past the table is refused.
#[test]
fn get_real_of_a_run_equals_reading_one_by_one() {
    let mut i = initialized(Interface::CoSimulation);
    i.do_step(0.0, 0.5).unwrap();
    let run: Vec<u32> = (0..vr("held")).collect();
    let mut bulk = vec![0.0; run.len()];
    i.get_real(&run, &mut bulk).unwrap();
    let single: Vec<f64> = run.iter().map(|v| real(&mut i, VARIABLES[*v as usize].name)).collect();
    assert_eq!(bulk, single);
    let (gapped, mut two_runs) = ([0, 1, 3, 4, 2], [0.0; 5]);
    i.get_real(&gapped, &mut two_runs).unwrap();
    assert_eq!(two_runs, gapped.map(|v| single[v as usize]), "runs with gaps");
    let into_boolean = [vr("held") - 1, vr("held")];
    assert!(i.get_real(&into_boolean, &mut [0.0; 2]).is_err());
    let beyond = [VARIABLES.len() as u32 - 1, VARIABLES.len() as u32];
    assert!(i.get_real(&beyond, &mut [0.0; 2]).is_err());
}

/// A String variable is stored as text: set (a copy is kept), read back, carried by an FMU
/// state and its serialization, and a String is no other type.
#[test]
fn a_string_is_kept_as_text_and_travels_with_fmu_states() {
    let text = |i: &mut Instance<Dahlquist>| {
        let mut out = [String::new()];
        i.get_string(&[vr("label")], &mut out).unwrap();
        out[0].clone()
    };
    let mut i = initialized(Interface::CoSimulation);
    assert_eq!(text(&mut i), "decay", "the start value");
    {
        let given = String::from("first run \u{e9}\u{2603} \"quoted\" <&>");
        i.set_string(&[vr("label")], &[given.as_str()]).unwrap();
    } // the importer's string is gone: the FMU kept its own copy
    assert_eq!(text(&mut i), "first run \u{e9}\u{2603} \"quoted\" <&>");
    let h = i.get_fmu_state(None).unwrap();
    let bytes = serialized(&i, h);
    i.set_string(&[vr("label")], &["second"]).unwrap();
    assert_eq!(text(&mut i), "second");
    i.set_fmu_state(h).unwrap();
    assert_eq!(text(&mut i), "first run \u{e9}\u{2603} \"quoted\" <&>", "restored");
    let mut fresh = initialized(Interface::CoSimulation);
    let copy = fresh.deserialize(&bytes, None).unwrap();
    fresh.set_fmu_state(copy).unwrap();
    assert_eq!(text(&mut fresh), "first run \u{e9}\u{2603} \"quoted\" <&>", "deserialized");
    let r = i.get_real(&[vr("label")], &mut [0.0]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("is String label, not Real")));
    let r = i.set_string(&[vr("k")], &["1"]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("is Real k, not String")));
}

/// What GetString hands the C ABI points at the instance's own copies: a later Set does
/// not change them, and they stay readable until the next GetString.
#[test]
fn string_pointers_stay_valid_and_unchanged_until_the_next_get_string() {
    let mut i = initialized(Interface::CoSimulation);
    let mut out = [std::ptr::null(); 2];
    i.get_string_pointers(&[vr("label"), vr("label")], &mut out).unwrap();
    i.set_string(&[vr("label")], &["changed"]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    #[allow(unsafe_code)]
    fn read(p: *const std::ffi::c_char) -> String {
        // SAFETY: a pointer into the instance's returned strings, not yet replaced
        unsafe { std::ffi::CStr::from_ptr(p) }.to_str().unwrap().to_owned()
    }
    assert_eq!((read(out[0]), read(out[1])), ("decay".into(), "decay".into()));
    i.get_string_pointers(&[vr("label")], &mut out[..1]).unwrap();
    assert_eq!(read(out[0]), "changed");
    let r = i.get_string_pointers(&[vr("k")], &mut out[..1]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("is Real k, not String")));
}

/// The resources folder of fmi2Instantiate's URI reaches the model, and stays through a
/// reset and an FMU state restored from bytes.
#[test]
fn the_resources_folder_reaches_the_model_through_reset_and_fmu_states() {
    let folder = || Some(std::path::PathBuf::from("/tmp/an fmu/resources"));
    let mut i = initialized(Interface::CoSimulation);
    i.set_resource_location(Some("file:///tmp/an%20fmu/resources"));
    assert_eq!(i.model().resources, folder());
    let h = i.get_fmu_state(None).unwrap();
    let bytes = serialized(&i, h);
    i.reset().unwrap();
    assert_eq!(i.model().resources, folder(), "after reset");
    let copy = i.deserialize(&bytes, None).unwrap();
    i.set_fmu_state(copy).unwrap();
    assert_eq!(i.model().resources, folder(), "after a deserialized state");
    i.set_resource_location(Some("http://example.org/r"));
    assert_eq!(i.model().resources, None, "not a file: URI");
    let mut j = instance3(Interface::CoSimulation, (false, false));
    j.set_resource_path(Some("/opt/fmu/resources/"));
    assert_eq!(j.model().resources, Some("/opt/fmu/resources/".into()));
}

use crate::status::Status;

/// The messages an instance logs, with their status and category.
#[derive(Clone, Default)]
struct Recorded(std::rc::Rc<std::cell::RefCell<Vec<(Status, String, String)>>>);

impl crate::status::Log for Recorded {
    fn emit(&self, status: Status, category: &str, message: &str) {
        self.0.borrow_mut().push((status, category.into(), message.into()));
    }
}

/// A model's warnings ([`crate::Model::take_warnings`]) end initialization with a Warning:
/// each is logged once, in the model's order, in the warning category; the instance is
/// initialized and steps; a run without any ends with OK.
#[test]
fn a_models_warnings_are_logged_once_as_exit_initialization_mode_returns_a_warning() {
    for standard in [crate::state::Standard::Fmi2, crate::state::Standard::Fmi3] {
        let log = Recorded::default();
        let guid = Some(crate::token::token::<Dahlquist>());
        let mut i = match standard {
            crate::state::Standard::Fmi2 => {
                Instance::<Dahlquist>::new(Box::new(log.clone()), 1, guid, true)
            }
            crate::state::Standard::Fmi3 => Instance::new_fmi3(
                Box::new(log.clone()),
                Interface::CoSimulation,
                guid,
                true,
                (false, false),
            ),
        }
        .ok()
        .unwrap();
        let fmi2 = standard == crate::state::Standard::Fmi2;
        let initialize = |i: &mut Instance<Dahlquist>| {
            if fmi2 {
                i.setup_experiment(None, 0.0, None).unwrap();
                i.enter_initialization_mode().unwrap();
            } else {
                i.enter_initialization_mode_with(None, 0.0, None).unwrap();
            }
        };
        i.set_real(&[vr("x0")], &[-2.0]).unwrap();
        initialize(&mut i);
        let r = i.exit_initialization_mode();
        let status = i.finish(Func::ExitInitializationMode, r);
        assert_eq!(status, Status::Warning);
        let name = Func::ExitInitializationMode.name(standard);
        let warned: Vec<_> = log.0.borrow().iter().filter(|m| m.0 != Status::Ok).cloned().collect();
        let expected =
            [format!("{name}: x0 = -2 is negative"), format!("{name}: x rises towards 0")];
        assert_eq!(warned.iter().map(|m| m.2.clone()).collect::<Vec<_>>(), expected);
        assert!(warned.iter().all(|m| m.0 == Status::Warning && m.1 == "logStatusWarning"));
        match standard {
            crate::state::Standard::Fmi2 => i.do_step(0.0, 0.5).unwrap(),
            crate::state::Standard::Fmi3 => {
                i.do_step_fmi3(0.0, 0.5, &mut StepEnd::default()).unwrap()
            }
        }
        assert!((real(&mut i, "x") + 2.0 * (-0.5f64).exp()).abs() < 1e-6);
        assert_eq!(log.0.borrow().iter().filter(|m| m.0 != Status::Ok).count(), 2, "once");
        i.reset().unwrap();
        initialize(&mut i);
        assert_eq!(i.exit_initialization_mode(), Ok(()), "x0 = 1 warns of nothing");
    }
}
