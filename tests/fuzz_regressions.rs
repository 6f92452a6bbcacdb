//! Replays inputs the fuzzers found (`tests/fuzz-regressions/TARGET/`, one
//! file per finding, kept after the fix) and a few fixed hostile byte
//! strings through every fuzz entry point: each must return, not panic.

use std::path::Path;

type Target = fn(&[u8]);

fn targets() -> [(&'static str, Target); 5] {
    use headmotion::fuzzing::*;
    [
        ("wav", wav),
        ("bvh", bvh),
        ("csv", csv),
        ("model", model),
        ("rig", rig),
    ]
}

#[test]
fn recorded_fuzz_findings_no_longer_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions");
    let mut replayed = 0;
    for (name, target) in targets() {
        let Ok(entries) = std::fs::read_dir(root.join(name)) else {
            continue;
        };
        for e in entries.flatten() {
            let bytes = std::fs::read(e.path()).unwrap();
            let r = std::panic::catch_unwind(|| target(&bytes));
            assert!(r.is_ok(), "{name}: {} panics", e.path().display());
            replayed += 1;
        }
    }
    eprintln!("replayed {replayed} recorded fuzz findings");
}

#[test]
fn hostile_bytes_do_not_panic_any_reader() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut noise = vec![0u8; 4096];
    for b in noise.iter_mut() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        *b = state as u8;
    }
    let inputs: Vec<Vec<u8>> = vec![
        Vec::new(),
        vec![0],
        noise.clone(),
        [b"RIFF".as_slice(), &[0xff; 4], b"WAVEfmt ", &[0xff; 40]].concat(),
        [
            b"glTF".as_slice(),
            &[2, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f],
            &noise[..64],
        ]
        .concat(),
        b"HIERARCHY\nROOT a\n{\nCHANNELS 99999999999\n".to_vec(),
        b"{\"format\":\"headmotion-model\",\"version\":1}".to_vec(),
        b"time_s,pitch_deg,yaw_deg,roll_deg\n1e308,1e308,-1e308,0\n".to_vec(),
    ];
    for (name, target) in targets() {
        for (i, input) in inputs.iter().enumerate() {
            let r = std::panic::catch_unwind(|| target(input));
            assert!(r.is_ok(), "{name} panics on input {i}");
        }
    }
}
