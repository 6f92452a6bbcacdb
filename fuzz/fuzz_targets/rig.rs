//! Fuzz target: see headmotion::fuzzing::rig.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    headmotion::fuzzing::rig(data);
});
