//! Model Exchange: the modes, the vectors and the event indicator (FMI 2.0 chapter 3, FMI 3.0 section 3.2).

use super::*;

/// Section 3.2.3: initialization ends in event mode; the importer leaves it with
/// fmi2NewDiscreteStates and fmi2EnterContinuousTimeMode, then integrates. Explicit
/// Euler here, against exp(-k t).
#[test]
fn model_exchange_runs_through_event_and_continuous_time_modes() {
    let mut i = initialized(Interface::ModelExchange);
    assert_eq!(i.state(), State::EventMode);
    let mut info = EventInfo { new_discrete_states_needed: true, ..Default::default() };
    i.new_discrete_states(&mut info).unwrap();
    assert_eq!(info, EventInfo::default());
    assert!(
        matches!(i.do_step(0.0, 0.1), Err(Fault::Refused(m)) if m.contains("CoSimulation function"))
    );
    i.enter_continuous_time_mode().unwrap();
    let (mut x, mut dx, h) = ([0.0], [0.0], 1e-4);
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [1.0]);
    for n in 1..=10_000 {
        i.get_derivatives(&mut dx).unwrap();
        x[0] += h * dx[0];
        i.set_time(n as f64 * h).unwrap();
        i.set_continuous_states(&x).unwrap();
        assert_eq!(i.completed_integrator_step(), Ok((false, false)));
    }
    let exact = (-1.0f64).exp();
    assert!((real(&mut i, "x") - exact).abs() < 1e-4, "first order in h");
    let mut nominal = [0.0];
    i.get_nominals(&mut nominal).unwrap();
    assert_eq!(nominal, [1.0]);
    i.enter_event_mode().unwrap();
    i.terminate().unwrap();
    assert_eq!(i.state(), State::Terminated);
}

#[test]
fn model_exchange_refuses_wrong_sizes_non_finite_states_and_wrong_modes() {
    let mut i = initialized(Interface::ModelExchange);
    assert!(i.set_continuous_states(&[0.5]).is_err(), "not in event mode");
    i.enter_continuous_time_mode().unwrap();
    let r = i.set_continuous_states(&[0.5, 0.5]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("nx = 2")));
    let r = i.set_continuous_states(&[f64::NAN]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("x[0] = NaN")));
    assert!(i.get_derivatives(&mut []).is_err());
    assert!(i.get_event_indicators(&mut [0.0; 3]).is_err());
    assert!(i.set_time(f64::INFINITY).is_err());
    assert!(i.new_discrete_states(&mut EventInfo::default()).is_err(), "not in event mode");
    assert!(i.set_integer(&[], &[]).is_err(), "no discrete Set in continuous-time mode");
    assert!(i.set_real(&[vr("k")], &[2.0]).is_err(), "tunable parameters: event mode only");
    assert_eq!(i.state(), State::ContinuousTimeMode);
    let mut x = [0.0];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [1.0], "nothing was applied");
    i.enter_event_mode().unwrap();
    i.set_real(&[vr("k")], &[2.0]).unwrap();
    let mut dx = [0.0];
    i.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-2.0]);
}

/// An event indicator at 0 is the edge of the model's domain: the event there ends the
/// run with terminateSimulation and a warning that names the indicator.
#[test]
fn an_event_indicator_reaching_zero_terminates_the_simulation_with_a_warning() {
    let mut i = instance(Interface::ModelExchange);
    i.set_real(&[vr("x_end")], &[0.5]).unwrap();
    i.enter_initialization_mode().unwrap();
    let mut z = [0.0; 2];
    i.get_event_indicators(&mut z).unwrap();
    assert_eq!(z, [0.5, -0.5]);
    i.exit_initialization_mode().unwrap();
    i.new_discrete_states(&mut EventInfo::default()).unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.set_time(0.7).unwrap();
    i.set_continuous_states(&[0.49]).unwrap();
    i.get_event_indicators(&mut z).unwrap();
    assert!(z[0] < 0.0);
    i.enter_event_mode().unwrap();
    let mut info = EventInfo::default();
    let r = i.new_discrete_states(&mut info);
    assert!(
        matches!(r, Err(Fault::Warning(m)) if m.contains("above_end") && m.contains("t = 0.7"))
    );
    assert!(info.terminate_simulation);
    i.terminate().unwrap();
}

/// A switch indicator's sign change is an event the run goes on from: no termination,
/// the state kept, continuous-time mode again.
#[test]
fn a_switch_indicator_changing_sign_is_an_event_that_does_not_end_the_run() {
    let mut i = initialized(Interface::ModelExchange);
    i.new_discrete_states(&mut EventInfo::default()).unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.set_time(0.7).unwrap();
    i.set_continuous_states(&[0.49]).unwrap();
    let mut z = [0.0; 2];
    i.get_event_indicators(&mut z).unwrap();
    assert!(z[1] > 0.0, "past half: {z:?}");
    i.enter_event_mode().unwrap();
    let mut info = EventInfo::default();
    i.new_discrete_states(&mut info).unwrap();
    assert_eq!(info, EventInfo::default());
    i.enter_continuous_time_mode().unwrap();
    let mut x = [0.0];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.49]);
}

/// fmi3GetNumberOf*: the same counts as the model description's.
#[test]
fn fmi3_model_exchange_counts_states_and_event_indicators() {
    let i = instance3(Interface::ModelExchange, (true, true));
    assert_eq!(i.number_of_continuous_states(), Ok(1));
    assert_eq!(i.number_of_event_indicators(), Ok(2));
}

/// A continuous-time state is set by its value reference in continuous-time mode (FMI 2.0.5
/// section 3.2.3, fmi2SetReal condition 5) and, under FMI 3.0, in Event Mode (section
/// 2.3.5): the state vector and the derivative follow; FMI 2.0's event mode and
/// Co-Simulation (where x is an output) refuse it, a non-finite value is refused.
#[test]
fn a_continuous_state_is_set_by_its_value_reference_where_the_standard_allows() {
    let state_of = |i: &mut Instance<Dahlquist>| {
        let mut x = [0.0];
        i.get_continuous_states(&mut x).unwrap();
        x[0]
    };
    let mut i = initialized(Interface::ModelExchange);
    let r = i.set_real(&[vr("x")], &[0.5]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("cannot be set in state eventMode")));
    i.new_discrete_states(&mut EventInfo::default()).unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.set_real(&[vr("x")], &[0.5]).unwrap();
    assert_eq!(state_of(&mut i), 0.5);
    assert_eq!(real(&mut i, "x"), 0.5);
    assert_eq!(real(&mut i, "der(x)"), -0.5, "the derivative at the new state");
    let r = i.set_real(&[vr("x")], &[f64::NAN]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("not a finite number")));
    assert_eq!(state_of(&mut i), 0.5, "nothing changed");
    let mut cs = initialized(Interface::CoSimulation);
    let r = cs.set_real(&[vr("x")], &[0.5]);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("cannot be set in state")));
    let mut three = initialized3(Interface::ModelExchange, (false, false));
    assert_eq!(three.state(), State::EventMode);
    three.set_real(&[vr("x")], &[0.25]).unwrap();
    let mut x = [0.0];
    three.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.25]);
}

/// FMI 2.0.5 section 2.1.6: nothing is computed past a defined stop time (1 here, from 0);
/// a solver may look ahead by 1/50 of the run (fmpy's CVode: its steps are at most that
/// long). Without a stop time there is no limit.
#[test]
fn time_past_the_stop_time_is_refused_beyond_a_solvers_look_ahead() {
    let mut i = initialized(Interface::ModelExchange);
    i.new_discrete_states(&mut EventInfo::default()).unwrap();
    i.enter_continuous_time_mode().unwrap();
    assert_eq!(crate::instance::look_ahead(0.0, 1.0), 0.02 + 16.0 * f64::EPSILON);
    i.set_time(1.0 + 0.0199).unwrap();
    let refused = i.set_time(1.0 + 0.0201);
    assert!(
        matches!(&refused, Err(Fault::Refused(m)) if m.contains("time = 1.0201 is past the stop time 1")
            && m.contains("the time stays 1.0199")),
        "{refused:?}"
    );
    assert_eq!(i.state(), State::ContinuousTimeMode, "FMI 2.0: a refusal changes nothing");
    i.set_time(1.0).unwrap();
    let mut free = instance(Interface::ModelExchange);
    free.setup_experiment(None, 0.0, None).unwrap();
    free.enter_initialization_mode().unwrap();
    free.exit_initialization_mode().unwrap();
    free.new_discrete_states(&mut EventInfo::default()).unwrap();
    free.enter_continuous_time_mode().unwrap();
    free.set_time(1e9).unwrap();
}
