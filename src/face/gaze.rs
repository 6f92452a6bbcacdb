//! Gaze that holds its target while the head moves: the fixations of
//! [`super::animate::gaze`] are directions in the world (the camera at
//! (0, 0), aversions off it), and the eyes counter-rotate against the head
//! to keep them, as the vestibulo-ocular reflex does. Sits after the head
//! motion in [`crate::perform`], which alone knows both.
//!
//! Convention (DESIGN.md, Gaze): for small angles the eyes' world yaw is
//! head yaw + gaze yaw, and their world pitch (+up) is gaze pitch − head
//! pitch (+pitch turns the face down). So holding a world direction
//! (yaw w, pitch v) takes gaze = (w − head yaw, v + head pitch), limited to
//! the eyes' comfortable range [`EYE_RANGE_DEG`].

use crate::motion::Pose;

/// How far the eyes turn in the head, degrees, before they stop following
/// (people turn the head rather than hold the eyes further).
pub const EYE_RANGE_DEG: f32 = 30.0;

/// Turns world-fixed fixations `world` (yaw, pitch per frame) into eye
/// rotations in the head posed by `poses` (same frames).
pub fn hold_in_world(world: &[(f32, f32)], poses: &[Pose]) -> Vec<(f32, f32)> {
    world
        .iter()
        .zip(poses)
        .map(|((yaw, pitch), pose)| {
            (
                (yaw - pose.yaw).clamp(-EYE_RANGE_DEG, EYE_RANGE_DEG),
                (pitch + pose.pitch).clamp(-EYE_RANGE_DEG, EYE_RANGE_DEG),
            )
        })
        .collect()
}

/// Pearson correlation of frame-to-frame changes of `a` and `b`.
pub fn velocity_correlation(a: &[f32], b: &[f32]) -> f64 {
    let da: Vec<f64> = a.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    let db: Vec<f64> = b.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    crate::stats::pearson(&da, &db)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eyes_counter_rotate_so_the_world_gaze_holds() {
        let n = 1200;
        let poses: Vec<Pose> = (0..n)
            .map(|j| {
                let t = j as f32 / 120.0;
                Pose::new(4.0 * (1.3 * t).sin(), 10.0 * (0.7 * t).sin(), 0.0)
            })
            .collect();
        // On the camera for the first half, averted 6 degrees after.
        let world: Vec<(f32, f32)> = (0..n)
            .map(|j| if j < n / 2 { (0.0, 0.0) } else { (6.0, -2.0) })
            .collect();
        let eyes = hold_in_world(&world, &poses);
        let head_yaw: Vec<f32> = poses.iter().map(|p| p.yaw).collect();
        let eye_yaw: Vec<f32> = eyes.iter().map(|g| g.0).collect();
        let r = velocity_correlation(&head_yaw[..n / 2], &eye_yaw[..n / 2]);
        assert!(r < -0.99, "{r}");
        // The world direction is the target again.
        for j in 0..n {
            let w = (eyes[j].0 + poses[j].yaw, eyes[j].1 - poses[j].pitch);
            assert!((w.0 - world[j].0).abs() < 1e-4 && (w.1 - world[j].1).abs() < 1e-4);
        }
        // Beyond the eyes' range they stop.
        let far = hold_in_world(&[(0.0, 0.0)], &[Pose::new(0.0, 50.0, 0.0)]);
        assert_eq!(far[0].0, -EYE_RANGE_DEG);
    }
}
