//! The fuzz target of the path-file parsers (OpenDRIVE plan views, segment tables):
//! `cargo fuzz run --fuzz-dir fuzz path_file` (from `fmu-src/`); the program is the crate's (`src/path_file.rs`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| diffdrive_fmu_fuzz::path_file::run(data));
