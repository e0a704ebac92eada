//! The fuzz target of the SSP checker: `cargo fuzz run --fuzz-dir fuzz ssp`; the program is the crate's
//! (`src/ssp.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| diffdrive_fmu_fuzz::ssp::run(data));
