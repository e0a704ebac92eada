//! The coupling extension's parameters (the book's "Beyond the paper").

use diffdrive_model::controller::Coupling;

/// The coupling extension the parameters choose (the book's "Beyond the paper"): `None`, the
/// paper's law, unless `adapt_coupling` is set; the gains are checked either way.
pub fn coupling(
    adapt_coupling: bool,
    gamma_beta: f64,
    gamma_mu: f64,
    radius: f64,
) -> Result<Option<Coupling>, String> {
    let coupling = Coupling { gamma_beta, gamma_mu, radius };
    coupling.validate().map_err(crate::catalogue::named)?;
    Ok(adapt_coupling.then_some(coupling))
}
