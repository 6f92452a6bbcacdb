//! Fuzz target: see headmotion::fuzzing::csv.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    headmotion::fuzzing::csv(data);
});
