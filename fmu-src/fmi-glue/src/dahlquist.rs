//! The glue's own test model, Dahlquist's `x' = -k x`, solved exactly over each step: the
//! glue's state machines, refusals, rollback and FMU states are tested on it, without any
//! robot. Its event indicator `x - x_end` ends a Model Exchange run where x falls to x_end,
//! and a Co-Simulation step stops there (the edge of the model's domain); steps longer than
//! [`BUDGET`] stop after it, and longer than [`LONGEST`] are refused at their start (shorter
//! steps would pass); the Boolean `held` stops the decay.

use model_description::{BaseUnit, DefaultExperiment, Unit};

use crate::variables::index_of;
use crate::{Model, ModelInfo, Phase, StepFailure, Variable};

const VARIABLES: [Variable; 7] = [
    Variable::parameter("k", Some("1/s"), 1.0, "Decay rate").tunable(),
    Variable::parameter("x0", None, 1.0, "Initial value"),
    Variable::output("x", None, "The decaying value"),
    Variable::derivative("der(x)", "x", None, "Its rate, -k x"),
    Variable::parameter("x_end", None, 0.0, "The value at which a run ends"),
    Variable::local("above_end", None, "x - x_end: the run ends where it reaches 0")
        .event_indicator(),
    Variable::boolean_parameter("held", false, "x is held (no decay) while true").tunable(),
];

const fn at(name: &str) -> usize {
    index_of(&VARIABLES, name)
}

#[derive(Clone, Debug, Default)]
pub struct Dahlquist {
    values: [f64; VARIABLES.len()],
    x: [f64; 1],
}

/// A step stops after this many seconds (as a solver's budget), its state valid there.
pub const BUDGET: f64 = 10.0;
/// A longer step is refused before it starts.
pub const LONGEST: f64 = 100.0;

impl Dahlquist {
    fn rate(&self) -> f64 {
        let held = self.values[const { at("held") }] != 0.0;
        if held {
            0.0
        } else {
            self.values[const { at("k") }]
        }
    }

    fn store(&mut self) {
        let rate = self.rate();
        let v = &mut self.values;
        v[const { at("x") }] = self.x[0];
        v[const { at("der(x)") }] = -rate * self.x[0];
        v[const { at("above_end") }] = self.x[0] - v[const { at("x_end") }];
    }
}

impl Model for Dahlquist {
    const INFO: ModelInfo = ModelInfo {
        model_name: "Dahlquist",
        model_identifier: "Dahlquist",
        guid: "{00000000-0000-4000-8000-00000000da11}",
        description: "x' = -k x",
        units: &[Unit { name: "1/s", base: BaseUnit { kg: 0, m: 0, s: -1, rad: 0 } }],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
            tolerance: 1e-6,
        },
    };
    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn update(&mut self, phase: Phase) -> Result<(), String> {
        let k = self.values[const { at("k") }];
        if !(k.is_finite() && k >= 0.0) {
            return Err(format!("k = {k} must be finite and >= 0"));
        }
        if phase == Phase::Start {
            self.x[0] = self.values[const { at("x0") }];
        }
        self.store();
        Ok(())
    }

    fn step(&mut self, h: f64, _: f64) -> Result<(), StepFailure> {
        let retry = |advanced, message| Err(StepFailure { advanced, message, retry: true });
        if h > LONGEST {
            return retry(0.0, format!("a step of {h} s is longer than {LONGEST} s"));
        }
        let (span, rate, end) = (h.min(BUDGET), self.rate(), self.values[const { at("x_end") }]);
        let x = self.x[0] * (-rate * span).exp();
        if end > 0.0 && self.x[0] > end && x <= end {
            let advanced = (self.x[0] / end).ln() / rate;
            self.x[0] = end;
            self.store();
            let message = "x reached x_end".into();
            return Err(StepFailure { advanced, message, retry: false });
        }
        self.x[0] = x;
        self.store();
        if span < h {
            return retry(span, format!("the step's budget ends after {BUDGET} s"));
        }
        Ok(())
    }

    fn continuous_state(&self) -> &[f64] {
        &self.x
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        match x {
            [v] => {
                self.x[0] = *v;
                Ok(())
            }
            _ => Err(format!("{} state values, the model has 1", x.len())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::{EventInfo, StepEnd, LAST_SUCCESSFUL_TIME};
    use crate::state::{Func, Interface, State};
    use crate::state_store::Handle;
    use crate::status::Silent;
    use crate::{description, Fault, Instance};

    fn vr(name: &str) -> u32 {
        at(name) as u32
    }

    fn instance(interface: Interface) -> Instance<Dahlquist> {
        let guid = Some(Dahlquist::INFO.guid);
        Instance::new(Box::new(Silent), interface as i32, guid, false).ok().unwrap()
    }

    fn initialized(interface: Interface) -> Instance<Dahlquist> {
        let mut i = instance(interface);
        i.setup_experiment(None, 0.0, Some(1.0)).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    fn real(i: &mut Instance<Dahlquist>, name: &str) -> f64 {
        let mut x = [0.0];
        i.get_real(&[vr(name)], &mut x).unwrap();
        x[0]
    }

    #[test]
    fn model_description_offers_both_interfaces_and_has_no_problems() {
        let md = description::<Dahlquist>();
        let xml = model_description::to_xml(&md);
        assert_eq!(model_description::check(&xml, &md), Vec::<String>::new());
        assert!(md.model_exchange.is_some());
        assert_eq!(md.number_of_event_indicators(), 1);
        assert_eq!(md.state_indices(), [at("x") + 1]);
        assert_eq!(md.derivative_indices(), [at("der(x)") + 1]);
    }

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
    fn snapshot_rollback_continues_bit_identically() {
        let mut i = initialized(Interface::CoSimulation);
        i.do_step(0.0, 0.5).unwrap();
        let saved = i.get_fmu_state(None).unwrap();
        i.do_step(0.5, 0.25).unwrap();
        let first = real(&mut i, "x");
        i.set_fmu_state(saved).unwrap();
        i.do_step(0.5, 0.25).unwrap();
        assert_eq!(real(&mut i, "x").to_bits(), first.to_bits());
        assert_eq!(i.real_status(LAST_SUCCESSFUL_TIME), Ok(0.75));
    }

    /// The bytes of fmi2SerializeFMUstate for `h`.
    fn serialized(i: &Instance<Dahlquist>, h: Handle) -> Vec<u8> {
        let mut bytes = vec![0; i.serialized_size(h).unwrap()];
        i.serialize(h, &mut bytes).unwrap();
        bytes
    }

    /// An instance owns its FMU states: a freed one, another instance's or a made-up value
    /// is refused with the reason; overwriting keeps the handle; freeing the instance frees
    /// every state it still holds (the Box drop, checked by valgrind on the built FMUs).
    #[test]
    fn fmu_states_belong_to_the_instance_that_made_them() {
        let mut a = initialized(Interface::CoSimulation);
        let mut b = initialized(Interface::CoSimulation);
        let h = a.get_fmu_state(None).unwrap();
        let refused = |r: Result<(), Fault>| match r {
            Err(Fault::Refused(m)) => m,
            other => panic!("accepted: {other:?}"),
        };
        assert!(refused(b.set_fmu_state(h)).contains("belongs to another instance"));
        a.do_step(0.0, 0.5).unwrap();
        assert_eq!(a.get_fmu_state(Some(h)), Ok(h), "a non-NULL state is overwritten");
        assert_eq!(a.saved_states(), 1);
        let foreign = Handle::from_address(0x5555_0000).unwrap();
        assert!(refused(a.set_fmu_state(foreign)).contains("foreign or corrupted pointer"));
        assert!(matches!(a.get_fmu_state(Some(foreign)), Err(Fault::Refused(_))));
        a.free_fmu_state(h).unwrap();
        assert!(refused(a.set_fmu_state(h)).contains("was freed"));
        assert!(refused(a.free_fmu_state(h)).contains("was freed"), "no double free");
        assert_eq!(a.saved_states(), 0);
        for _ in 0..5 {
            a.get_fmu_state(None).unwrap();
        }
        assert_eq!(a.saved_states(), 5);
        a.do_step(0.5, 0.5).unwrap();
        assert_eq!(b.state(), State::StepComplete, "refusals changed nothing");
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

    #[test]
    fn serialized_state_restores_into_a_fresh_instance_bit_identically() {
        for interface in [Interface::CoSimulation, Interface::ModelExchange] {
            let mut a = initialized(interface);
            a.set_real(&[vr("k")], &[1.5]).unwrap();
            let saved = a.get_fmu_state(None).unwrap();
            let bytes = serialized(&a, saved);
            let mut b = instance(interface);
            let restored = b.deserialize(&bytes, None).unwrap();
            b.set_fmu_state(restored).unwrap();
            assert_eq!(b.state(), a.state());
            assert_eq!(real(&mut b, "der(x)").to_bits(), real(&mut a, "der(x)").to_bits());
        }
    }

    #[test]
    fn a_state_of_the_other_interface_is_refused() {
        let mut cs = initialized(Interface::CoSimulation);
        let mut me = initialized(Interface::ModelExchange);
        let saved = cs.get_fmu_state(None).unwrap();
        let restored = me.deserialize(&serialized(&cs, saved), None).unwrap();
        let r = me.set_fmu_state(restored);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("CoSimulation instance")));
        assert_eq!(me.state(), State::EventMode);
    }

    #[test]
    fn truncated_corrupted_or_foreign_buffers_are_refused() {
        let mut i = initialized(Interface::CoSimulation);
        let h = i.get_fmu_state(None).unwrap();
        let bytes = serialized(&i, h);
        let mut refused = |b: &[u8]| match i.deserialize(b, None) {
            Err(Fault::Refused(m)) => m,
            _ => panic!("accepted a bad buffer"),
        };
        assert!(refused(&bytes[..bytes.len() - 1]).contains("truncated"));
        assert!(refused(&bytes[..10]).contains("header"));
        assert!(refused(&[]).contains("header"));
        let mut flipped = bytes.clone();
        flipped[40] ^= 0x10;
        assert!(refused(&flipped).contains("checksum"));
        let mut version = bytes.clone();
        version[8] = 9;
        assert!(refused(&version).contains("version 9"));
        assert!(refused(b"PK\x03\x04 not a state at all, just some bytes").contains("header"));
        // every single-byte truncation and corruption is refused, never accepted or panicking
        for n in 0..bytes.len() {
            assert!(i.deserialize(&bytes[..n], None).is_err(), "prefix of {n} bytes accepted");
            let mut c = bytes.clone();
            c[n] = c[n].wrapping_add(1);
            assert!(i.deserialize(&c, None).is_err(), "byte {n} changed and accepted");
        }
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0; 16]);
        assert!(i.deserialize(&longer, None).is_ok(), "bytes past the state's length are ignored");
        assert_eq!(i.saved_states(), 2, "the refused buffers made no state");
    }

    /// An importer that never frees its FMU states gets fmi2Error past MAX_LIVE of them, not
    /// an abort when memory runs out; freeing one makes room again.
    #[test]
    fn past_max_live_fmu_states_get_fmu_state_is_refused() {
        let mut i = initialized(Interface::CoSimulation);
        let mut last = None;
        for _ in 0..crate::state_store::MAX_LIVE {
            last = Some(i.get_fmu_state(None).unwrap());
        }
        let r = i.get_fmu_state(None);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("free some")));
        i.free_fmu_state(last.unwrap()).unwrap();
        assert!(i.get_fmu_state(None).is_ok());
    }

    /// A forged state with a valid checksum obeys the rules of fmi2SetReal and of
    /// initialization, checked when it is deserialized (not at the next read).
    #[test]
    fn forged_states_with_a_valid_checksum_are_refused_at_deserialize() {
        let mut i = initialized(Interface::CoSimulation);
        i.do_step(0.0, 0.5).unwrap();
        let h = i.get_fmu_state(None).unwrap();
        let bytes = serialized(&i, h);
        // layout of serialize.rs: header, GUID, interface, standard, state, flags, time,
        // stop, tolerance, values
        let flags = 8 + 4 + 8 + 4 + Dahlquist::INFO.guid.len() + 3;
        let tolerance = flags + 1 + 8 + 8;
        let first_value = tolerance + 8 + 4;
        let forge = |at: usize, patch: &[u8]| {
            let mut b = bytes.clone();
            b[at..at + patch.len()].copy_from_slice(patch);
            crate::serialize::reseal(&mut b);
            b
        };
        let mut refused = |b: Vec<u8>| match i.deserialize(&b, None) {
            Err(Fault::Refused(m)) => m,
            other => panic!("a forged state was accepted: {other:?}"),
        };
        let k = first_value; // k is the first settable variable
        assert!(refused(forge(k, &(-1.0f64).to_le_bytes())).contains("k = -1 must be"));
        assert!(refused(forge(k, &f64::NAN.to_le_bytes())).contains("k = NaN"));
        let cleared = bytes[flags] & !8;
        assert!(refused(forge(flags, &[cleared])).contains("initialized = false"));
        let mut b = forge(flags, &[bytes[flags] | 16]);
        b[tolerance..tolerance + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
        crate::serialize::reseal(&mut b);
        assert!(refused(b).contains("tolerance = -1.0 in the state"));
        let held = first_value + 8 * 3; // after k, x0 and x_end
        let half = refused(forge(held, &0.5f64.to_le_bytes()));
        assert!(half.contains("held = 0.5 is neither false (0) nor true (1)"), "{half}");
        assert_eq!(i.saved_states(), 1, "no forged state was kept");
        assert!(i.deserialize(&forge(k, &2.0f64.to_le_bytes()), None).is_ok(), "a valid k");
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
        let single: Vec<f64> =
            run.iter().map(|v| real(&mut i, VARIABLES[*v as usize].name)).collect();
        assert_eq!(bulk, single);
        let (gapped, mut two_runs) = ([0, 1, 3, 4, 2], [0.0; 5]);
        i.get_real(&gapped, &mut two_runs).unwrap();
        assert_eq!(two_runs, gapped.map(|v| single[v as usize]), "runs with gaps");
        let into_boolean = [vr("held") - 1, vr("held")];
        assert!(i.get_real(&into_boolean, &mut [0.0; 2]).is_err());
        let beyond = [VARIABLES.len() as u32 - 1, VARIABLES.len() as u32];
        assert!(i.get_real(&beyond, &mut [0.0; 2]).is_err());
    }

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
        assert!(i.get_event_indicators(&mut [0.0; 2]).is_err());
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
        let mut z = [0.0];
        i.get_event_indicators(&mut z).unwrap();
        assert_eq!(z, [0.5]);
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

    /// A model without continuous states has no `<ModelExchange>` in its description, and
    /// fmi2Instantiate for Model Exchange refuses it.
    #[test]
    fn a_model_without_states_offers_co_simulation_only() {
        #[derive(Clone, Default)]
        struct Constant([f64; 1]);
        impl Model for Constant {
            const INFO: ModelInfo = Dahlquist::INFO;
            const VARIABLES: &'static [Variable] = &[Variable::output("y", None, "always 0")];
            fn values(&self) -> &[f64] {
                &self.0
            }
            fn values_mut(&mut self) -> &mut [f64] {
                &mut self.0
            }
            fn update(&mut self, _: Phase) -> Result<(), String> {
                Ok(())
            }
            fn step(&mut self, _: f64, _: f64) -> Result<(), StepFailure> {
                Ok(())
            }
            fn continuous_state(&self) -> &[f64] {
                &[]
            }
            fn set_continuous_state(&mut self, _: &[f64]) -> Result<(), String> {
                Ok(())
            }
        }
        assert!(description::<Constant>().model_exchange.is_none());
        let guid = Some(Constant::INFO.guid);
        let me = Instance::<Constant>::new(Box::new(Silent), 0, guid, false);
        assert!(me.err().unwrap().1.contains("offers Co-Simulation only"));
        assert!(Instance::<Constant>::new(Box::new(Silent), 1, guid, false).is_ok());
    }

    fn instance3(interface: Interface, options: (bool, bool)) -> Instance<Dahlquist> {
        let token = Some(Dahlquist::INFO.guid);
        Instance::new_fmi3(Box::new(Silent), interface, token, false, options).ok().unwrap()
    }

    fn initialized3(interface: Interface, options: (bool, bool)) -> Instance<Dahlquist> {
        let mut i = instance3(interface, options);
        i.enter_initialization_mode_with(None, 0.0, Some(1000.0)).unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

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

    /// A state taken through one standard is refused by an instance of the other, however
    /// it travels (FMU state or serialized bytes).
    #[test]
    fn a_state_of_the_other_standard_is_refused() {
        let mut two = initialized(Interface::CoSimulation);
        let mut three = initialized3(Interface::CoSimulation, (false, false));
        let saved = two.get_fmu_state(None).unwrap();
        let r = three.deserialize(&serialized(&two, saved), None);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("through Fmi2")));
        let saved = three.get_fmu_state(None).unwrap();
        let bytes = serialized(&three, saved);
        let mut fresh = instance3(Interface::CoSimulation, (false, false));
        let h = fresh.deserialize(&bytes, None).unwrap();
        fresh.set_fmu_state(h).unwrap();
        assert_eq!(fresh.state(), State::StepComplete);
    }

    /// fmi3GetNumberOf*: the same counts as the model description's.
    #[test]
    fn fmi3_model_exchange_counts_states_and_event_indicators() {
        let i = instance3(Interface::ModelExchange, (true, true));
        assert_eq!(i.number_of_continuous_states(), Ok(1));
        assert_eq!(i.number_of_event_indicators(), Ok(1));
    }
}
