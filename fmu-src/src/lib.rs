//! The robot model (crate `diffdrive-model`, no FMI) bound to the FMI 2.0 and 3.0 glue (crate
//! `fmi-glue`, no robot); each FMU is a tiny crate in `fmus/` whose library is one
//! `fmi_glue::export!` line over its binding here.
//!
//! - `robot`, `plant`, `adaptive_controller`: the three FMUs, each a variable table binding
//!   the model to the glue (the closed loop, the plant alone, the controller alone);
//!   `first_order_lag`: the example FMU of the book's "Adding an FMU", no robot in it;
//! - [`catalogue`]: the variable rows the robot FMUs share, and start values computed from
//!   the robot's initial state; [`shared`]: their units and internal-step rules;
//! - [`registry`]: the one list of the FMUs; it declares their modules.
#![deny(unsafe_code)]

pub mod catalogue;
pub mod registry;
pub mod shared;

/// `pub mod` for every binding of the registry.
macro_rules! binding_modules {
    ($($id:ident: $module:ident::$binding:ident, $package:literal;)*) => { $(pub mod $module;)* };
}
for_each_fmu!(binding_modules);
for_each_example_fmu!(binding_modules);
