//! What of build-fmu other programs use: the SSP archive of this project's system, written
//! and checked ([`ssp`]; the fuzz target fuzzes the checker).

pub mod ssp;
