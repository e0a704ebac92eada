//! DiffDriveRobot: the closed loop of [`crate::model`] bound to the FMI glue. The table
//! [`VARIABLES`] is the one declaration of the FMU's variables; the model description is
//! written from it, and the model keeps every value in one array indexed by value reference.

use crate::fmi::variables::index_of;
use crate::fmi::{Model, ModelInfo, StepFailure, Variable};
use crate::model::closed_loop::{ClosedLoop, InitialErrors, Outputs, State};
use crate::model::controller::{Controller, Gains};
use crate::model::dynamics::{Plant, RobotParams};
use crate::model::path::Path;
use crate::shared::{check_internal_step, check_substeps, PAPER_EXPERIMENT, UNITS};

const N: usize = VARIABLES.len();

/// Value array, closed loop and simulated state of one robot.
#[derive(Clone, Debug)]
pub struct Robot {
    /// every variable's value, indexed by value reference
    values: [f64; N],
    closed_loop: ClosedLoop,
    state: State,
    /// the derivative at `state`, for the next step's first stage (dropped by any change)
    rate: Option<State>,
}

impl Default for Robot {
    fn default() -> Self {
        Robot {
            values: [0.0; N],
            closed_loop: ClosedLoop::default(),
            state: State::zeros(),
            rate: None,
        }
    }
}

/// The value reference of a variable, checked at compile time.
const fn at(name: &str) -> usize {
    index_of(&VARIABLES, name)
}

impl Robot {
    fn build(&self) -> Result<ClosedLoop, String> {
        let v = &self.values;
        let path = Path::from_parameters(
            v[const { at("path_type") }] as i32,
            v[const { at("path_radius") }],
        )?;
        let gains = Gains {
            k1: v[const { at("k1") }],
            k2: v[const { at("k2") }],
            gamma_rho: v[const { at("gamma_rho") }],
            k_v: v[const { at("k_v") }],
        };
        gains.validate()?;
        check_internal_step(v[const { at("h_max") }])?;
        let robot = RobotParams {
            m: v[const { at("m") }],
            j: v[const { at("J") }],
            b: v[const { at("b") }],
            r: v[const { at("r") }],
            c: v[const { at("c") }],
        };
        Ok(ClosedLoop {
            plant: Plant::new(robot)?,
            path,
            controller: Controller { gains, mass_times_radius: robot.m * robot.r },
        })
    }

    fn initial_errors(&self) -> InitialErrors {
        let v = &self.values;
        InitialErrors {
            e_y: v[const { at("e_y_0") }],
            e_theta: v[const { at("e_theta_0") }],
            e_omega: v[const { at("e_omega_0") }],
            v: v[const { at("v_ref") }],
            a_hat: v[const { at("a_hat_0") }],
        }
    }

    /// Writes the outputs into their slots of the value array.
    fn store(&mut self, o: &Outputs) {
        let c = &o.control;
        let v = &mut self.values;
        v[const { at("x") }] = o.x;
        v[const { at("y") }] = o.y;
        v[const { at("theta") }] = o.theta;
        v[const { at("v") }] = o.v;
        v[const { at("omega") }] = o.omega;
        v[const { at("e_y") }] = o.e_y;
        v[const { at("e_theta") }] = o.e_theta;
        v[const { at("e_omega") }] = c.e_omega;
        v[const { at("omega_d") }] = c.omega_d;
        v[const { at("u1") }] = c.u1;
        v[const { at("u2") }] = c.u2;
        v[const { at("tau1") }] = c.tau1;
        v[const { at("tau2") }] = c.tau2;
        v[const { at("rho_hat") }] = o.rho_hat;
        v[const { at("a_hat") }] = 1.0 / o.rho_hat;
        v[const { at("omega_r") }] = c.omega_r;
        v[const { at("s") }] = o.s;
    }
}

impl Model for Robot {
    const INFO: ModelInfo = ModelInfo {
        model_name: "DiffDriveRobot",
        model_identifier: "DiffDriveRobot",
        guid: "{8c4e1b7a-3f2d-4c59-9a61-d1f0b2e7c4a3}",
        description: "Differential-drive mobile robot (Boltzmann-Hamel dynamics) following a \
                      path under a two-layer adaptive controller that estimates its inertia",
        units: UNITS,
        default_experiment: PAPER_EXPERIMENT,
    };

    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn values(&self) -> &[f64] {
        &self.values
    }

    fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    fn update(&mut self, initialized: bool) -> Result<(), String> {
        self.closed_loop = self.build()?;
        if !initialized {
            self.state = self.closed_loop.initial_state(&self.initial_errors())?;
        }
        let v_ref = self.values[const { at("v_ref") }];
        let (rate, out) =
            self.closed_loop.evaluate(&self.state, v_ref).map_err(|e| e.to_string())?;
        self.rate = Some(rate);
        self.store(&out);
        Ok(())
    }

    fn step(&mut self, h: f64) -> Result<(), StepFailure> {
        let (v_ref, h_max) =
            (self.values[const { at("v_ref") }], self.values[const { at("h_max") }]);
        check_substeps(h, h_max)?;
        let cl = self.closed_loop;
        match cl.advance(self.state, self.rate.take(), v_ref, (0.0, h), h_max) {
            Ok(end) => {
                (self.state, self.rate) = (end.state, Some(end.rate));
                self.store(&end.read);
                Ok(())
            }
            Err(stop) => {
                // the stopped state passed its evaluation, so its outputs exist
                if let Ok((rate, out)) = cl.evaluate(&stop.state, v_ref) {
                    (self.state, self.rate) = (stop.state, Some(rate));
                    self.store(&out);
                }
                let advanced = if self.state == stop.state { stop.time } else { 0.0 };
                Err(StepFailure { advanced, message: stop.error.to_string() })
            }
        }
    }

    fn continuous_state(&self) -> &[f64] {
        self.state.as_slice()
    }

    fn set_continuous_state(&mut self, x: &[f64]) -> Result<(), String> {
        if x.len() != self.state.len() {
            return Err(format!("{} state values, the robot has {}", x.len(), self.state.len()));
        }
        self.state.copy_from_slice(x);
        self.rate = None;
        Ok(())
    }
}

type V = Variable;

/// The FMU's variables; a value reference is the index here (append only).
#[rustfmt::skip]
const VARIABLES: [V; 34] = [
    V::parameter("m", Some("kg"), 9.0, "Total mass of the robot (body and wheels), Pioneer 3-DX"),
    V::parameter("J", Some("kg.m2"), 0.5, "Moment of inertia about the vertical axis through P"),
    V::parameter("b", Some("m"), 0.5, "Wheel base: distance between the driving wheels"),
    V::parameter("r", Some("m"), 0.1, "Wheel radius"),
    V::parameter("c", Some("m"), 0.0, "Distance of the centre of mass ahead of P (0: the paper's linearized case)"),
    V::parameter("k1", Some("1/s"), 2.0, "Outer-loop gain k1 of eq. (22)").tunable(),
    V::parameter("k2", Some("1/s"), 2.0, "Inner-loop gain k2 of eq. (32)").tunable(),
    V::parameter("gamma_rho", Some("kg.m2.s2"), 2.0, "Adaptation gain gamma_rho of eq. (33)").tunable(),
    V::parameter("k_v", Some("1/s"), 5.0, "Gain of the speed loop u1 = m r k_v (v_ref - v)").tunable(),
    V::parameter("a_hat_0", Some("1/(kg.m2)"), 1.0, "Initial estimate a_hat(0) = 1/rho_hat(0) of a = b/(2 r J)"),
    V::parameter("path_radius", Some("m"), 2.0, "Radius of the counter-clockwise circular path centred at the origin"),
    V::parameter("e_y_0", Some("m"), 0.5, "Initial lateral error e_y(0), positive towards the circle's centre"),
    V::parameter("e_theta_0", Some("rad"), 0.2, "Initial heading error e_theta(0)"),
    V::parameter("e_omega_0", Some("rad/s"), 0.1, "Initial angular-velocity error e_omega(0) = omega(0) - omega_d(0)"),
    V::parameter("h_max", Some("s"), 1e-3, "Longest internal RK4 step; each communication step is split into equal steps no longer than this"),
    V::integer_parameter("path_type", (0, 0, 1), "Reference path: 0 circle of radius path_radius, 1 straight line along x"),
    V::input("v_ref", Some("m/s"), 1.0, "Reference forward speed held by the speed loop; v(0) = v_ref"),
    V::output("x", Some("m"), "x position of P"),
    V::output("y", Some("m"), "y position of P"),
    V::output("theta", Some("rad"), "Heading angle theta (continuous, not wrapped)"),
    V::output("v", Some("m/s"), "Forward speed of P, eq. (5)"),
    V::output("omega", Some("rad/s"), "Angular velocity, eq. (5)"),
    V::output("e_y", Some("m"), "Lateral path error, eq. (17)"),
    V::output("e_theta", Some("rad"), "Heading path error, eq. (17)"),
    V::output("e_omega", Some("rad/s"), "Angular-velocity error omega - omega_d"),
    V::output("omega_d", Some("rad/s"), "Desired angular velocity, eq. (22)"),
    V::output("u1", Some("N.m"), "Sum of the wheel torques tau1 + tau2, eq. (26)"),
    V::output("u2", Some("N.m"), "Difference of the wheel torques tau1 - tau2, eq. (32)"),
    V::output("tau1", Some("N.m"), "Torque of the right wheel"),
    V::output("tau2", Some("N.m"), "Torque of the left wheel"),
    V::output("rho_hat", Some("kg.m2"), "Estimate of rho = 1/a = 2 r J / b, eq. (33)"),
    V::output("a_hat", Some("1/(kg.m2)"), "Estimate of a = b/(2 r J), 1/rho_hat"),
    V::output("omega_r", Some("rad/s"), "Angular velocity of the path frame, eq. (20)"),
    V::output("s", Some("m"), "Arc length of the projection point R travelled since the start"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::abi::LogSink;
    use crate::fmi::state::{Func, State};
    use crate::fmi::{description, Fault, Instance};
    use crate::model::closed_loop::State as Continuous;

    fn vr(name: &str) -> u32 {
        VARIABLES.iter().position(|v| v.name == name).unwrap() as u32
    }

    fn initialized() -> Instance<Robot> {
        let mut i =
            Instance::new(LogSink::silent(), 1, Some(Robot::INFO.guid), false).ok().unwrap();
        i.setup_experiment(0.0, Some(20.0)).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    fn outputs(i: &mut Instance<Robot>) -> Vec<f64> {
        let vrs: Vec<u32> = (0..VARIABLES.len() as u32).filter(|&v| v != vr("path_type")).collect();
        let mut out = vec![0.0; vrs.len()];
        i.get_real(&vrs, &mut out).unwrap();
        out
    }

    /// Every output slot of the value array is written by the model, at initialization and
    /// after a step: none keeps the NaN it was filled with.
    #[test]
    fn the_model_writes_every_output_of_the_table() {
        let mut robot: Robot = crate::fmi::variables::with_start_values();
        for (slot, v) in robot.values.iter_mut().zip(&VARIABLES) {
            if v.causality == model_description::Causality::Output {
                *slot = f64::NAN;
            }
        }
        robot.update(false).unwrap();
        assert!(robot.values.iter().all(|x| x.is_finite()), "{:?}", robot.values);
        robot.values.iter_mut().skip(vr("x") as usize).for_each(|x| *x = f64::NAN);
        robot.step(0.01).unwrap();
        assert!(robot.values.iter().all(|x| x.is_finite()), "{:?}", robot.values);
        assert_eq!(robot.continuous_state().len(), Continuous::zeros().len());
    }

    #[test]
    fn model_description_written_from_the_table_has_no_problems() {
        let md = description::<Robot>();
        let xml = model_description::to_xml(&md);
        assert_eq!(model_description::check(&xml, &md), Vec::<String>::new());
        assert_eq!(md.output_indices().len(), 17);
    }

    #[test]
    fn foreign_guid_and_model_exchange_are_refused() {
        let guid = Some(Robot::INFO.guid);
        assert!(Instance::<Robot>::new(LogSink::silent(), 0, guid, false).is_err());
        let err = Instance::<Robot>::new(LogSink::silent(), 1, Some("{x}"), false).err().unwrap();
        assert!(err.1.contains("does not match"));
        assert!(Instance::<Robot>::new(LogSink::silent(), 1, None, false).is_err());
    }

    #[test]
    fn snapshot_rollback_continues_bit_identically() {
        let mut i = initialized();
        i.do_step(0.0, 0.5).unwrap();
        let saved = i.snapshot().unwrap();
        i.do_step(0.5, 0.25).unwrap();
        let first = outputs(&mut i);
        i.restore(&saved).unwrap();
        i.do_step(0.5, 0.25).unwrap();
        assert_eq!(outputs(&mut i), first);
        assert_eq!(i.real_status(crate::fmi::instance::LAST_SUCCESSFUL_TIME), Ok(0.75));
    }

    #[test]
    fn refused_calls_change_nothing() {
        let mut i = initialized();
        let before = outputs(&mut i);
        assert!(matches!(i.enter_initialization_mode(), Err(Fault::Refused(_))));
        assert!(matches!(i.do_step(0.1, 0.1), Err(Fault::Refused(_))), "t off the FMU time");
        assert!(matches!(i.do_step(0.0, -0.1), Err(Fault::Refused(_))));
        assert!(matches!(i.do_step(0.0, f64::NAN), Err(Fault::Refused(_))));
        assert!(matches!(i.do_step(0.0, 21.0), Err(Fault::Refused(_))), "past the stop time");
        let r = i.set_real(&[vr("v_ref"), vr("k1")], &[0.5, f64::NAN]);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("k1 = NaN")));
        assert!(matches!(i.set_real(&[vr("m")], &[1.0]), Err(Fault::Refused(_))), "fixed");
        assert_eq!(i.state(), State::StepComplete);
        assert_eq!(outputs(&mut i), before, "v_ref of the refused SetReal was not applied");
        i.do_step(0.0, 0.1).unwrap();
    }

    #[test]
    fn importer_time_accumulation_is_accepted() {
        let mut i = initialized();
        let mut t = 0.0;
        for _ in 0..1000 {
            i.do_step(t, 0.01).unwrap();
            t += 0.01;
        }
        assert!(i.require(Func::DoStep).is_ok());
    }

    #[test]
    fn tunable_gain_and_input_take_effect_while_stepping() {
        let mut i = initialized();
        i.do_step(0.0, 1.0).unwrap();
        i.set_real(&[vr("v_ref")], &[1.5]).unwrap();
        i.do_step(1.0, 2.0).unwrap();
        let mut v = [0.0];
        i.get_real(&[vr("v")], &mut v).unwrap();
        assert!((v[0] - 1.5).abs() < 1e-3, "speed loop follows v_ref: v = {}", v[0]);
        i.set_real(&[vr("k1")], &[3.0]).unwrap();
        let mut k1 = [0.0];
        i.get_real(&[vr("k1")], &mut k1).unwrap();
        assert_eq!(k1[0], 3.0);
        let r = i.set_real(&[vr("k2"), vr("k1")], &[7.0, -1.0]);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("k1 = -1 must be")));
        let mut k = [0.0; 2];
        i.get_real(&[vr("k1"), vr("k2")], &mut k).unwrap();
        assert_eq!(k, [3.0, 2.0], "the refused call applied nothing");
        assert_eq!(i.state(), State::StepComplete);
    }

    #[test]
    fn serialized_state_restores_into_a_fresh_instance_bit_identically() {
        let mut a = initialized();
        a.set_real(&[vr("v_ref"), vr("k2")], &[1.2, 2.5]).unwrap();
        a.do_step(0.0, 0.3).unwrap();
        let saved = a.snapshot().unwrap();
        let bytes = saved.to_bytes();
        assert_eq!(a.serialized_size(&saved), Ok(bytes.len()));
        a.do_step(0.3, 0.7).unwrap();
        let expected = outputs(&mut a);

        let mut b =
            Instance::new(LogSink::silent(), 1, Some(Robot::INFO.guid), false).ok().unwrap();
        let restored = b.deserialize(&bytes).unwrap();
        b.restore(&restored).unwrap();
        assert_eq!(b.state(), State::StepComplete);
        b.do_step(0.3, 0.7).unwrap();
        assert_eq!(outputs(&mut b), expected);
    }

    #[test]
    fn truncated_corrupted_or_foreign_buffers_are_refused() {
        let i = initialized();
        let bytes = i.snapshot().unwrap().to_bytes();
        let refused = |b: &[u8]| match i.deserialize(b) {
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
            assert!(i.deserialize(&bytes[..n]).is_err(), "prefix of {n} bytes accepted");
            let mut c = bytes.clone();
            c[n] = c[n].wrapping_add(1);
            assert!(i.deserialize(&c).is_err(), "byte {n} changed and accepted");
        }
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0; 16]);
        assert!(i.deserialize(&longer).is_ok(), "bytes past the state's length are ignored");
    }

    /// The one-copy path of fmi2GetReal answers exactly like reading one by one, and a run
    /// that crosses an Integer variable is refused.
    #[test]
    fn get_real_of_a_run_equals_reading_one_by_one() {
        let mut i = initialized();
        i.do_step(0.0, 0.5).unwrap();
        let run: Vec<u32> = (vr("x")..VARIABLES.len() as u32).collect();
        let mut bulk = vec![0.0; run.len()];
        i.get_real(&run, &mut bulk).unwrap();
        let single: Vec<f64> = run
            .iter()
            .map(|v| {
                let mut x = [0.0];
                i.get_real(&[*v], &mut x).unwrap();
                x[0]
            })
            .collect();
        assert_eq!(bulk, single);
        let across = [vr("h_max"), vr("path_type"), vr("v_ref")];
        let r = i.get_real(&across, &mut [0.0; 3]);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("Integer path_type")));
        let beyond = [VARIABLES.len() as u32 - 1, VARIABLES.len() as u32];
        assert!(i.get_real(&beyond, &mut [0.0; 2]).is_err());
    }
}
