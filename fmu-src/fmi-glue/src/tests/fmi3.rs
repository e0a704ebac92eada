//! FMI 3.0's own rules: fmi3DoStep's out-arguments, Terminated after an error, Event Mode in Co-Simulation, the other standard's functions (FMI 3.0 sections 2.3, 4.2).

use super::*;

/// fmi3DoStep of a whole step: the exact solution, lastSuccessfulTime = t + h, no flags;
/// time (value reference after the model's variables) reads the instance's time.
#[test]
fn fmi3_co_simulation_steps_follow_the_exact_solution_and_report_the_time() {
    let mut i = initialized3(Interface::CoSimulation, (false, false));
    assert_eq!(i.state(), State::StepComplete, "Step Mode without eventModeUsed");
    let mut end = StepEnd::default();
    i.do_step_fmi3(0.0, 0.5, &mut end).unwrap();
    assert_eq!(end, StepEnd { last_successful_time: 0.5, ..StepEnd::default() });
    assert!((real(&mut i, "x") - (-0.5f64).exp()).abs() < 1e-15);
    let mut t = [0.0];
    i.get_real(&[Instance::<Dahlquist>::TIME], &mut t).unwrap();
    assert_eq!(t, [0.5]);
}

/// The edge of the domain ends an FMI 3.0 step with terminateSimulation at the time
/// x reached x_end (ln 2 for x0 = 1, x_end = 1/2, k = 1), earlyReturn only when allowed.
#[test]
fn fmi3_a_step_to_the_domain_edge_terminates_at_the_time_reached() {
    for early in [false, true] {
        let mut i = instance3(Interface::CoSimulation, (false, early));
        i.set_real(&[vr("x_end")], &[0.5]).unwrap();
        i.enter_initialization_mode_with(None, 0.0, None).unwrap();
        i.exit_initialization_mode().unwrap();
        let mut end = StepEnd::default();
        let r = i.do_step_fmi3(0.0, 1.0, &mut end);
        assert!(matches!(r, Err(Fault::Warning(m)) if m.contains("terminateSimulation")));
        assert!(end.terminate_simulation && end.early_return == early);
        assert!((end.last_successful_time - 2f64.ln()).abs() < 1e-15);
        assert!(i.terminate().is_ok(), "the importer then terminates");
    }
}

/// fmi3Discard leaves the FMU as before the call (section 4.2.1): a step refused at its
/// start is fmi3Discard; one stopped midway returns early when allowed, else fmi3Error
/// (the FMU is not where the importer thinks), which enters Terminated.
#[test]
fn fmi3_a_step_that_ends_short_is_discard_early_return_or_error() {
    let mut i = initialized3(Interface::CoSimulation, (false, false));
    let mut end = StepEnd::default();
    let r = i.do_step_fmi3(0.0, 2.0 * LONGEST, &mut end);
    assert!(matches!(r, Err(Fault::Discard(_))));
    assert_eq!((end.last_successful_time, real(&mut i, "x")), (0.0, 1.0));
    let r = i.do_step_fmi3(0.0, 2.0 * BUDGET, &mut end);
    assert!(matches!(r, Err(Fault::Error(m)) if m.contains("earlyReturnAllowed is false")));
    let mut early = initialized3(Interface::CoSimulation, (false, true));
    let r = early.do_step_fmi3(0.0, 2.0 * BUDGET, &mut end);
    assert!(matches!(r, Err(Fault::Warning(m)) if m.contains("returned early")));
    assert!(end.early_return && !end.terminate_simulation);
    assert_eq!(end.last_successful_time, BUDGET);
    let mut next = StepEnd::default();
    early.do_step_fmi3(BUDGET, 1.0, &mut next).unwrap();
    assert_eq!(next.last_successful_time, BUDGET + 1.0);
}

/// Any fmi3Error enters Terminated (section 2.3.1), from which getters still answer
/// and fmi3Reset recovers; an FMI 2.0 refusal leaves the state as it was.
#[test]
fn fmi3_an_error_enters_terminated_and_reset_recovers() {
    let mut i = initialized3(Interface::CoSimulation, (false, false));
    let r = i.get_real(&[99], &mut [0.0]);
    assert_eq!(i.finish(Func::GetReal, r), crate::status::Status::Error);
    assert_eq!(i.state(), State::Terminated);
    assert_eq!(real(&mut i, "x"), 1.0, "values readable for debugging");
    assert!(i.require(Func::Fmi3DoStep).is_err());
    i.reset().unwrap();
    assert_eq!(i.state(), State::Instantiated);
    let mut two = initialized(Interface::CoSimulation);
    let r = two.get_real(&[99], &mut [0.0]);
    two.finish(Func::GetReal, r);
    assert_eq!(two.state(), State::StepComplete);
}

/// With eventModeUsed, initialization ends in Event Mode; fmi3UpdateDiscreteStates
/// needs nothing, fmi3EnterStepMode goes on, and fmi3EnterEventMode is allowed from Step
/// Mode; without it fmi3EnterEventMode is refused.
#[test]
fn fmi3_co_simulation_event_mode_only_with_event_mode_used() {
    let mut i = initialized3(Interface::CoSimulation, (true, false));
    assert_eq!(i.state(), State::EventMode);
    let mut e = EventInfo::default();
    i.new_discrete_states(&mut e).unwrap();
    assert_eq!(e, EventInfo::default());
    i.enter_step_mode().unwrap();
    i.do_step_fmi3(0.0, 0.1, &mut StepEnd::default()).unwrap();
    i.enter_event_mode().unwrap();
    let mut plain = initialized3(Interface::CoSimulation, (false, false));
    let r = plain.enter_event_mode();
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("eventModeUsed")));
}

/// A state taken in Co-Simulation's Event Mode cannot be restored into an instance made
/// without eventModeUsed (it never enters Event Mode), by handle or by bytes; an instance
/// with eventModeUsed takes it.
#[test]
fn fmi3_an_event_mode_state_is_refused_by_an_instance_without_event_mode() {
    let mut events = initialized3(Interface::CoSimulation, (true, false));
    let h = events.get_fmu_state(None).unwrap();
    let bytes = serialized(&events, h);
    let mut plain = initialized3(Interface::CoSimulation, (false, false));
    let copy = plain.deserialize(&bytes, None).unwrap();
    let r = plain.set_fmu_state(copy);
    assert!(matches!(&r, Err(Fault::Refused(m)) if m.contains("never enters")), "{r:?}");
    plain.enter_step_mode().unwrap_err();
    let mut other = initialized3(Interface::CoSimulation, (true, false));
    let copy = other.deserialize(&bytes, None).unwrap();
    other.set_fmu_state(copy).unwrap();
    assert_eq!(other.state(), State::EventMode);
}

/// fmi3EvaluateDiscreteStates with providesEvaluateDiscreteStates false is ignored in
/// Event Mode (FMI 3.0.2 section 2.3.5): fmi3OK, and the instance goes on.
#[test]
fn fmi3_evaluate_discrete_states_is_ignored_in_event_mode() {
    let mut i = initialized3(Interface::ModelExchange, (false, false));
    assert_eq!(i.state(), State::EventMode);
    i.evaluate_discrete_states().unwrap();
    let mut e = EventInfo::default();
    i.new_discrete_states(&mut e).unwrap();
    i.enter_continuous_time_mode().unwrap();
    let r = i.evaluate_discrete_states();
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not allowed in state")));
}

/// The library exports both standards on one handle table: an instance refuses the
/// other standard's functions, fmi2DoStep and fmi3DoStep (whose rules differ) included.
#[test]
fn an_instance_refuses_the_other_standards_functions() {
    let mut two = initialized(Interface::CoSimulation);
    let mut three = initialized3(Interface::CoSimulation, (false, false));
    let r = two.do_step_fmi3(0.0, 0.1, &mut StepEnd::default());
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not a function of Fmi2")));
    let r = three.do_step(0.0, 0.1);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not a function of Fmi3")));
    assert!(three.setup_experiment(None, 0.0, None).is_err());
    assert!(two.enter_step_mode().is_err());
    assert!(
        two.do_step(0.0, 0.1).is_ok()
            && three.do_step_fmi3(0.0, 0.1, &mut StepEnd::default()).is_ok()
    );
}
