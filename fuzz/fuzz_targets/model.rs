//! Fuzz target: see headmotion::fuzzing::model.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    headmotion::fuzzing::model(data);
});
