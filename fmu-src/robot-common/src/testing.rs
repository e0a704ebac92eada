//! Checks every binding's Model Exchange view the same way (feature `testing`, for the
//! FMU crates' tests).

use fmi_glue::instance::EventInfo;
use fmi_glue::variables::states_and_derivatives;
use fmi_glue::Silent;
use fmi_glue::{Instance, Interface, Model};

/// The model description written from `M`'s table (its FMU's folder `folder`, for its
/// resources) reads back without a problem, and offers Model Exchange.
pub fn check_description<M: Model>(folder: &str) -> model_description::ModelDescription {
    let resources = std::path::Path::new(folder).join(M::INFO.resources_folder);
    let md = fmi_describe::description::<M>(Some(&resources));
    let xml = model_description::to_xml(&md);
    assert_eq!(model_description::check(&xml, &md), Vec::<String>::new());
    assert!(md.model_exchange.is_some(), "{}", M::INFO.model_name);
    md
}

/// An instance of `M` at its start values, initialized, in continuous-time mode.
pub fn continuous_time_instance<M: Model>() -> Instance<M> {
    let guid = Some(fmi_glue::token::token::<M>());
    let me = Interface::ModelExchange as i32;
    let mut i = Instance::new(Box::new(Silent), me, guid, false).ok().unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.new_discrete_states(&mut EventInfo::default()).unwrap();
    i.enter_continuous_time_mode().unwrap();
    i
}

fn co_simulation_instance<M: Model>() -> Instance<M> {
    let guid = Some(fmi_glue::token::token::<M>());
    let cs = Interface::CoSimulation as i32;
    let mut i = Instance::new(Box::new(Silent), cs, guid, false).ok().unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

/// At the start values: the state vector is the state variables' values, the
/// derivatives are the derivative variables' values, and each derivative matches the
/// difference quotient of a co-simulation step of 1e-6 s to 1e-5 (relative).
pub fn check_model_exchange<M: Model>() {
    let pairs = states_and_derivatives(M::VARIABLES);
    let (states, rates): (Vec<u32>, Vec<u32>) = pairs.iter().copied().unzip();
    let nx = pairs.len();
    assert!(nx <= M::default().continuous_state().len(), "{}", M::INFO.model_name);
    let mut me = continuous_time_instance::<M>();
    let (mut x, mut dx, mut read) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]);
    me.get_continuous_states(&mut x).unwrap();
    me.get_real(&states, &mut read).unwrap();
    assert_eq!(x, read, "state vector of {}", M::INFO.model_name);
    me.get_derivatives(&mut dx).unwrap();
    me.get_real(&rates, &mut read).unwrap();
    assert_eq!(dx, read, "derivatives of {}", M::INFO.model_name);

    let h = 1e-6;
    let mut cs = co_simulation_instance::<M>();
    let mut x0 = vec![0.0; nx];
    cs.get_real(&states, &mut x0).unwrap();
    assert_eq!(x0, x, "the same initial state in both interfaces");
    cs.do_step(0.0, h).unwrap();
    let mut x1 = vec![0.0; nx];
    cs.get_real(&states, &mut x1).unwrap();
    for k in 0..nx {
        let quotient = (x1[k] - x0[k]) / h;
        let name = M::VARIABLES[rates[k] as usize].name;
        assert!(
            (quotient - dx[k]).abs() <= 1e-5 * (1.0 + dx[k].abs()),
            "{}: {name} = {} but the step gives {quotient}",
            M::INFO.model_name,
            dx[k]
        );
    }
}
