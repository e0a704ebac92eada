//! The description of the glue's test models (`fmi_glue::fixtures`): both interfaces, no
//! problems, and the dependencies of their equations.

use fmi_glue::fixtures::{vr, Constant, Dahlquist};

use crate::description;

#[test]
fn model_description_offers_both_interfaces_and_has_no_problems() {
    let md = description::<Dahlquist>(None);
    let xml = model_description::to_xml(&md);
    assert_eq!(model_description::check(&xml, &md), Vec::<String>::new());
    assert!(md.model_exchange.is_some());
    assert_eq!(md.number_of_event_indicators(), 2);
    assert_eq!(md.state_indices(), [vr("x") as usize + 1]);
    assert_eq!(md.derivative_indices(), [vr("der(x)") as usize + 1]);
}

/// A model without continuous states has no `<ModelExchange>` (section 3.3.1).
#[test]
fn a_model_without_states_offers_co_simulation_only() {
    assert!(description::<Constant>(None).model_exchange.is_none());
    assert!(description::<Constant>(None).capabilities.can_get_and_set_fmu_state);
}

/// `<InitialUnknowns>` (FMI 2.0.5 section 2.2.8): the outputs and the state derivatives,
/// with the states themselves, since x = x0 is computed in Initialization Mode: x and der(x).
#[test]
fn the_initial_unknowns_are_the_state_and_its_derivative() {
    let md = description::<Dahlquist>(None);
    let (x, der) = (vr("x") as usize + 1, vr("der(x)") as usize + 1);
    assert_eq!(md.initial_unknown_indices(), [x, der]);
}

/// The dependencies come from running the equations: x' = -k x depends on the state x by the
/// tunable factor -k (or 0 while `held`), x itself on nothing (a state is a known), and at the
/// start x = x0 (constant factor 1) and x' = -k x0 (no structure); no unknown depends on
/// `label` or `x_end`. FMI 3.0 lists the parameters too: x' on k and `held`.
#[test]
fn the_dependencies_are_those_of_the_equations() {
    use model_description::{Dependency, DependencyKind::*};
    let md = description::<Dahlquist>(None);
    let d = |name: &str, kind| Dependency { known: vr(name), kind };
    assert_eq!(md.dependencies.of(vr("x"), false), Some(&[][..]));
    let rate = [d("k", Dependent), d("x", Tunable), d("held", Dependent)];
    assert_eq!(md.dependencies.of(vr("der(x)"), false), Some(&rate[..]));
    assert_eq!(md.dependencies.of(vr("x"), true), Some(&[d("x0", Constant)][..]));
    let start = [d("k", Dependent), d("x0", Dependent), d("held", Dependent)];
    assert_eq!(md.dependencies.of(vr("der(x)"), true), Some(&start[..]));
    // FMI 2.0 leaves the parameters out of <Derivatives> (section 2.2.8), 1-based indices
    let xml = model_description::to_xml(&md);
    let (x, der) = (vr("x") + 1, vr("der(x)") + 1);
    let derivative =
        format!(r#"<Unknown index="{der}" dependencies="{x}" dependenciesKind="tunable"/>"#);
    assert!(xml.contains(&derivative), "{xml}");
    assert!(xml.contains(&format!(r#"<Unknown index="{x}" dependencies=""/>"#)), "{xml}");
    let xml3 = model_description::to_xml3(&md);
    let (k, x, held) = (vr("k"), vr("x"), vr("held"));
    let derivative3 = format!(
        r#"<ContinuousStateDerivative valueReference="{}" dependencies="{k} {x} {held}" dependenciesKind="dependent tunable dependent"/>"#,
        vr("der(x)")
    );
    assert!(xml3.contains(&derivative3), "{xml3}");
}
