//! Measures of head motion against real motion: per-frame angle distance,
//! angular speed, spread, and speech–motion coupling. Poses in, numbers out.

use crate::motion::Pose;
use crate::stats::{mean_std, moving_average, pearson};

/// Per-frame Euclidean distance between Euler-angle triples, degrees.
pub fn distances(a: &[Pose], b: &[Pose]) -> Vec<f64> {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            (((p.pitch - q.pitch).powi(2) + (p.yaw - q.yaw).powi(2) + (p.roll - q.roll).powi(2))
                as f64)
                .sqrt()
        })
        .collect()
}

pub fn pose_rows(p: &[Pose]) -> Vec<Vec<f64>> {
    p.iter()
        .map(|p| vec![p.pitch as f64, p.yaw as f64, p.roll as f64])
        .collect()
}

/// Angular speed per frame, degrees per second (first frame copies the second).
pub fn angular_speed(p: &[Pose], rate: f64) -> Vec<f64> {
    let mut v: Vec<f64> = p
        .windows(2)
        .map(|w| w[0].to_quat().angle_between(w[1].to_quat()).to_degrees() as f64 * rate)
        .collect();
    if let Some(&first) = v.first() {
        v.insert(0, first);
    }
    v
}

/// Smoothing window of the coupling measure, seconds.
pub const COUPLING_WINDOW_S: f64 = 0.2;

/// Speech–motion coupling: Pearson r between the 25 ms energy (dB) and the
/// head's angular speed, both smoothed over 200 ms.
pub fn coupling(energy_db: &[f32], poses: &[Pose], rate: f64) -> f64 {
    let w = (COUPLING_WINDOW_S * rate).round() as usize;
    let e: Vec<f64> = energy_db.iter().map(|v| *v as f64).collect();
    let e = moving_average(&e, w);
    let s = moving_average(&angular_speed(poses, rate), w);
    pearson(&e, &s)
}

/// Spread of a track: RMS over the three axes of each angle's standard
/// deviation, degrees.
pub fn spread(p: &[Pose]) -> f64 {
    let axis = |f: fn(&Pose) -> f32| mean_std(&p.iter().map(|x| f(x) as f64).collect::<Vec<_>>()).1;
    let (a, b, c) = (axis(|x| x.pitch), axis(|x| x.yaw), axis(|x| x.roll));
    ((a * a + b * b + c * c) / 3.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupling_sees_motion_that_follows_energy() {
        let rate = 120.0;
        let energy: Vec<f32> = (0..2400)
            .map(|i| if (i / 240) % 2 == 0 { -20.0 } else { -60.0 })
            .collect();
        let mut yaw = 0.0f32;
        let poses: Vec<Pose> = energy
            .iter()
            .enumerate()
            .map(|(i, e)| {
                if *e > -30.0 {
                    yaw += 0.2 * ((i as f32) * 0.05).sin();
                }
                Pose::new(0.0, yaw, 0.0)
            })
            .collect();
        assert!(coupling(&energy, &poses, rate) > 0.5);
        let still = vec![Pose::NEUTRAL; 2400];
        assert_eq!(coupling(&energy, &still, rate), 0.0);
    }
}
