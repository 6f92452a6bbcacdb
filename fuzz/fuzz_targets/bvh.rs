//! Fuzz target: see headmotion::fuzzing::bvh.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    headmotion::fuzzing::bvh(data);
});
