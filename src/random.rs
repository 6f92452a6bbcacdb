//! Counter-based randomness (docs/DESIGN.md, Conventions, Randomness): every
//! random number is a pure function of (seed, stream, index), so a frame's
//! noise, blinks or sampled path never depend on which other frames were
//! made, or in what order. The mixing function is SplitMix64's finaliser,
//! applied to the three keys folded together.

/// Named streams, so two uses of the same seed never share numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    PoseNoisePitch = 1,
    PoseNoiseYaw = 2,
    PoseNoiseRoll = 3,
    BigramPath = 4,
    Blinks = 5,
    Gaze = 6,
    MotionUnits = 7,
    /// When nods fall (the nod layer after the motion units).
    Nods = 8,
    /// Whether a blink moves to a pause.
    BlinkAtPause = 9,
    /// A blink's speed.
    BlinkSpeed = 10,
    /// Whether a fixation returns to the camera.
    GazeReturn = 11,
    /// Where a fixation away from the camera looks (yaw, pitch).
    GazeTarget = 12,
}

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// 64 random bits for (seed, stream, index).
pub fn bits(seed: u64, stream: Stream, index: u64) -> u64 {
    let golden = 0x9e37_79b9_7f4a_7c15u64;
    mix(
        mix(mix(seed.wrapping_add(golden)) ^ (stream as u64).wrapping_mul(golden))
            ^ index.wrapping_add(golden),
    )
}

/// Uniform in [0, 1).
pub fn uniform(seed: u64, stream: Stream, index: u64) -> f64 {
    (bits(seed, stream, index) >> 11) as f64 / (1u64 << 53) as f64
}

/// Index drawn from the discrete distribution `p` by the uniform number `u`
/// (inverse of the cumulative sum; the last index takes any rounding left).
pub fn pick(p: &[f64], u: f64) -> usize {
    let mut acc = 0.0;
    for (i, v) in p.iter().enumerate() {
        acc += v;
        if u < acc {
            return i;
        }
    }
    p.len().saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_is_a_pure_function_with_a_flat_histogram() {
        assert_eq!(
            uniform(7, Stream::Blinks, 42),
            uniform(7, Stream::Blinks, 42)
        );
        assert_ne!(
            uniform(7, Stream::Blinks, 42),
            uniform(8, Stream::Blinks, 42)
        );
        assert_ne!(uniform(7, Stream::Blinks, 42), uniform(7, Stream::Gaze, 42));
        let mut bins = [0usize; 10];
        for i in 0..100_000 {
            let u = uniform(1, Stream::PoseNoiseYaw, i);
            assert!((0.0..1.0).contains(&u));
            bins[(u * 10.0) as usize] += 1;
        }
        for b in bins {
            assert!((9_500..10_500).contains(&b), "{bins:?}");
        }
    }
}
