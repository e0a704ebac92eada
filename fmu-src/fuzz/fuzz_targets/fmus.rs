//! The fuzz target of every FMU: `FUZZ_FMU=<model identifier> cargo fuzz run --fuzz-dir fuzz fmus`; the
//! program is the crate's (`src/lib.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| diffdrive_fmu_fuzz::run(data));
