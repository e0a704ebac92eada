//! Directional and adjoint derivatives (FMI 2.0.5 section 2.1.9, FMI 3.0.2 section 2.2.11):
//! the knowns and unknowns each state allows, the arrays' lengths, and the adjoint as the
//! transpose of the directional derivative.

use super::*;

fn directional(
    i: &mut Instance<Dahlquist>,
    unknowns: &[&str],
    knowns: &[(&str, f64)],
) -> Result<Vec<f64>, Fault> {
    let u: Vec<u32> = unknowns.iter().map(|n| vr(n)).collect();
    let k: Vec<u32> = knowns.iter().map(|(n, _)| vr(n)).collect();
    let seed: Vec<f64> = knowns.iter().map(|(_, s)| *s).collect();
    let mut out = vec![f64::NAN; u.len()];
    i.directional_derivative(&u, &k, &seed, &mut out).map(|()| out)
}

fn refusal(r: Result<Vec<f64>, Fault>) -> String {
    match r {
        Err(Fault::Refused(m)) => m,
        other => panic!("not refused: {other:?}"),
    }
}

/// In Initialization Mode the knowns are parameters and inputs: x = x0 and x' = -k x0, so
/// dx/dx0 = 1, dx'/dx0 = -k, dx'/dk = -x0 (here k = 2, x0 = 3).
#[test]
fn in_initialization_mode_the_initial_unknowns_follow_the_parameters() {
    let mut i = instance(Interface::ModelExchange);
    i.set_real(&[vr("k"), vr("x0")], &[2.0, 3.0]).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    let d = directional(&mut i, &["x", "der(x)"], &[("x0", 1.0)]).unwrap();
    assert_eq!(d, [1.0, -2.0]);
    let d = directional(&mut i, &["der(x)"], &[("k", 1.0), ("x0", 0.5)]).unwrap();
    assert_eq!(d, [-3.0 - 1.0]);
    let m = refusal(directional(&mut i, &["x"], &[("x", 1.0)]));
    assert!(m.contains("x (value reference 2) is neither an input nor a parameter"), "{m}");
    let m = refusal(directional(&mut i, &["k"], &[("x0", 1.0)]));
    assert!(m.contains("k (value reference 0) is not an initial unknown"), "{m}");
}

/// After initialization the knowns are the state, the inputs and the tunable parameters:
/// dx'/dx = -k and dx'/dk = -x; a fixed parameter is refused, naming why.
#[test]
fn after_initialization_the_state_and_tunable_parameters_are_the_knowns() {
    for interface in [Interface::ModelExchange, Interface::CoSimulation] {
        let mut i = initialized(interface);
        i.set_real(&[vr("k")], &[4.0]).unwrap();
        let d = directional(&mut i, &["der(x)", "x"], &[("x", 1.0)]).unwrap();
        assert_eq!(d, [-4.0, 1.0]);
        let d = directional(&mut i, &["der(x)"], &[("k", 1.0)]).unwrap();
        assert_eq!(d, [-1.0], "x = x0 = 1");
        let m = refusal(directional(&mut i, &["der(x)"], &[("x0", 1.0)]));
        assert!(m.contains("x0 (value reference 1) is a fixed parameter"), "{m}");
        let m = refusal(directional(&mut i, &["above_end"], &[("x", 1.0)]));
        assert!(m.contains("is neither an output nor a state derivative"), "{m}");
        let m = refusal(directional(&mut i, &["der(x)"], &[("held", 1.0)]));
        assert!(m.contains("is Boolean, not Real"), "{m}");
        let mut out = [0.0];
        let r = i.directional_derivative(&[vr("der(x)")], &[99], &[1.0], &mut out);
        assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("unknown value reference 99")));
        assert_eq!(out, [0.0], "a refusal writes nothing");
    }
}

/// Before initialization and after an error no derivative is defined (the function's mask).
#[test]
fn a_directional_derivative_before_initialization_is_refused() {
    let mut i = instance(Interface::CoSimulation);
    let m = refusal(directional(&mut i, &["x"], &[("x0", 1.0)]));
    assert!(m.contains("not allowed in state"), "{m}");
}

/// FMI 3.0 passes the arrays' lengths: nSeed must be nKnowns (nUnknowns for the adjoint)
/// and nSensitivity nUnknowns (nKnowns); the adjoint is the transpose,
/// w . (J v) = (J^T w) . v, and `time` is a known nothing depends on.
#[test]
fn fmi3_adjoint_is_the_transpose_and_lengths_are_checked() {
    let mut i = initialized3(Interface::ModelExchange, (false, false));
    i.set_real(&[vr("k")], &[0.7]).unwrap();
    let (u, k) = ([vr("der(x)"), vr("x")], [vr("x"), vr("k"), Instance::<Dahlquist>::TIME]);
    let mut jac = [[0.0; 3]; 2];
    for (c, _) in k.iter().enumerate() {
        let mut seed = [0.0; 3];
        seed[c] = 1.0;
        let mut col = [0.0; 2];
        i.directional_derivative(&u, &k, &seed, &mut col).unwrap();
        (jac[0][c], jac[1][c]) = (col[0], col[1]);
    }
    assert_eq!(jac, [[-0.7, -1.0, 0.0], [1.0, 0.0, 0.0]]);
    let w = [0.3, -2.0];
    let mut adj = [0.0; 3];
    i.adjoint_derivative(&u, &k, &w, &mut adj).unwrap();
    for c in 0..3 {
        assert_eq!(adj[c], w[0] * jac[0][c] + w[1] * jac[1][c]);
    }
    let r = i.adjoint_derivative(&u, &k, &[1.0; 3], &mut adj);
    assert!(
        matches!(r, Err(Fault::Refused(m)) if m.contains("nSeed = 3 must equal nUnknowns = 2"))
    );
    let r = i.directional_derivative(&u, &k, &[1.0; 3], &mut [0.0; 3]);
    assert!(
        matches!(r, Err(Fault::Refused(m)) if m.contains("nSensitivity = 3 must equal nUnknowns = 2"))
    );
}

/// The initial unknowns the instance accepts are those of `<InitialUnknowns>` (FMI 2.0.5
/// section 2.2.8; one rule, `ScalarVariable::is_initial_unknown`, which the description
/// follows too): the state x, computed from x0 in Initialization Mode, and its derivative.
#[test]
fn the_initial_unknowns_accepted_are_the_state_and_its_derivative() {
    let states: Vec<u32> =
        crate::variables::states_and_derivatives(VARIABLES).iter().map(|p| p.0).collect();
    let derivatives: Vec<u32> =
        crate::variables::states_and_derivatives(VARIABLES).iter().map(|p| p.1).collect();
    let roles = crate::instance::derivatives_roles(VARIABLES, &states, &derivatives);
    let got: Vec<usize> = (0..VARIABLES.len())
        .filter(|&vr| roles[vr] & crate::instance::INITIAL_UNKNOWN != 0)
        .collect();
    assert_eq!(got, [vr("x") as usize, vr("der(x)") as usize]);
}
