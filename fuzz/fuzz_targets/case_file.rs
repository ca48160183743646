//! Fuzz target `case_file`: the body is `fuzz/bodies.rs`, shared with `tests/fuzz_regressions.rs`.
#![no_main]
#![allow(dead_code)]

include!("../bodies.rs");

libfuzzer_sys::fuzz_target!(|data: &[u8]| case_file(data));
