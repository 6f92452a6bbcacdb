//! Fuzz target: see headmotion::fuzzing::wav.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    headmotion::fuzzing::wav(data);
});
