//! Head-pose conventions: Euler angles ↔ rotations, and slerp resampling.
//!
//! Every stage that touches a head pose goes through this module so the one
//! convention holds everywhere (docs/DESIGN.md, Conventions):
//! `R = Ry(yaw) · Rx(pitch) · Rz(roll)` (column vectors, degrees), which
//! makes +pitch turn the face down, +yaw turn it toward the subject's left
//! (the viewer's right) and +roll tilt it toward the subject's right
//! shoulder (the viewer's left), with +Y up and the face looking along +Z.

use glam::{Mat3, Quat, Vec3};

/// A head pose in degrees, in the convention of docs/DESIGN.md (Conventions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    pub pitch: f32,
    pub yaw: f32,
    pub roll: f32,
}

impl Pose {
    pub const NEUTRAL: Pose = Pose {
        pitch: 0.0,
        yaw: 0.0,
        roll: 0.0,
    };

    pub fn new(pitch: f32, yaw: f32, roll: f32) -> Self {
        Pose { pitch, yaw, roll }
    }

    /// `q_y(yaw) ⊗ q_x(pitch) ⊗ q_z(roll)`.
    pub fn to_quat(self) -> Quat {
        Quat::from_rotation_y(self.yaw.to_radians())
            * Quat::from_rotation_x(self.pitch.to_radians())
            * Quat::from_rotation_z(self.roll.to_radians())
    }

    /// Inverse of [`Pose::to_quat`]; pitch comes back in [-90°, 90°].
    pub fn from_quat(q: Quat) -> Self {
        let m = Mat3::from_quat(q.normalize());
        // With R = Ry·Rx·Rz: R[1][2] = -sin(pitch), R[0][2] = sin(yaw)cos(pitch),
        // R[2][2] = cos(yaw)cos(pitch), R[1][0] = cos(pitch)sin(roll),
        // R[1][1] = cos(pitch)cos(roll) (row, column). glam stores columns.
        let r = |row: usize, col: usize| m.col(col)[row];
        let pitch = (-r(1, 2)).clamp(-1.0, 1.0).asin();
        let (yaw, roll) = if r(1, 2).abs() < 0.999_999 {
            (r(0, 2).atan2(r(2, 2)), r(1, 0).atan2(r(1, 1)))
        } else {
            // Gimbal lock: only yaw ± roll is defined; put it all in yaw.
            ((-r(2, 0)).atan2(r(0, 0)), 0.0)
        };
        Pose {
            pitch: pitch.to_degrees(),
            yaw: yaw.to_degrees(),
            roll: roll.to_degrees(),
        }
    }

    pub fn is_finite(self) -> bool {
        self.pitch.is_finite() && self.yaw.is_finite() && self.roll.is_finite()
    }
}

/// Direction a rotation sends the face's forward axis (+Z) to.
pub fn facing(q: Quat) -> Vec3 {
    q * Vec3::Z
}

/// Shortest-arc spherical interpolation between two poses.
pub fn slerp(a: Quat, b: Quat, t: f32) -> Quat {
    // glam's slerp already takes the shorter arc.
    a.slerp(b, t).normalize()
}

/// Gaze as (yaw, pitch) in degrees: +yaw looks toward the subject's left
/// (viewer's right), +pitch looks up. Returns the eyeball's rotation.
pub fn gaze_quat(yaw_deg: f32, pitch_deg: f32) -> Quat {
    // An eye looking up rotates its +Z toward +Y, which is a negative
    // rotation about +X in the head-pose convention (where +pitch is down).
    Quat::from_rotation_y(yaw_deg.to_radians()) * Quat::from_rotation_x(-pitch_deg.to_radians())
}

/// Quaternion logarithm of a unit quaternion: axis · half-angle.
pub fn quat_log(q: Quat) -> Vec3 {
    let v = Vec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-9 {
        return Vec3::ZERO;
    }
    v / s * s.atan2(q.w)
}

/// Inverse of [`quat_log`].
pub fn quat_exp(v: Vec3) -> Quat {
    let a = v.length();
    if a < 1e-9 {
        return Quat::IDENTITY;
    }
    let axis = v / a;
    Quat::from_xyzw(
        axis.x * a.sin(),
        axis.y * a.sin(),
        axis.z * a.sin(),
        a.cos(),
    )
}

/// Keys flipped into one hemisphere chain (each within 90° in 4-D of the
/// one before), so interpolation never takes the long way round.
fn same_hemisphere(keys: &[Quat]) -> Vec<Quat> {
    let mut out: Vec<Quat> = Vec::with_capacity(keys.len());
    for &k in keys {
        let k = k.normalize();
        match out.last() {
            Some(prev) if prev.dot(k) < 0.0 => out.push(-k),
            _ => out.push(k),
        }
    }
    out
}

/// Spherical cubic interpolation (Shoemake's squad) through `keys` placed
/// at times i / key_rate, sampled at j / out_rate for `frames` frames: C¹
/// through every key, built from slerps. Times past the last key hold it.
pub fn squad_resample(keys: &[Quat], key_rate: f64, out_rate: f64, frames: usize) -> Vec<Quat> {
    if keys.is_empty() {
        return vec![Quat::IDENTITY; frames];
    }
    let q = same_hemisphere(keys);
    let n = q.len();
    // Inner control points s_i = q_i · exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1})) / 4).
    let control: Vec<Quat> = (0..n)
        .map(|i| {
            let prev = q[i.saturating_sub(1)];
            let next = q[(i + 1).min(n - 1)];
            let inv = q[i].inverse();
            let t = (quat_log(inv * next) + quat_log(inv * prev)) * -0.25;
            (q[i] * quat_exp(t)).normalize()
        })
        .collect();
    (0..frames)
        .map(|j| {
            let x = j as f64 / out_rate * key_rate;
            let i = x.floor() as usize;
            if i + 1 >= n {
                return q[n - 1];
            }
            let h = (x - i as f64) as f32;
            let a = q[i].slerp(q[i + 1], h);
            let b = control[i].slerp(control[i + 1], h);
            a.slerp(b, 2.0 * h * (1.0 - h)).normalize()
        })
        .collect()
}

/// Average rotation (the normalised sum, each quaternion flipped into the
/// first one's hemisphere; accurate for the spread of head poses): a key
/// pose's window, or a take's mean orientation.
pub fn mean_quat(window: &[Quat]) -> Quat {
    let Some(first) = window.first() else {
        return Quat::IDENTITY;
    };
    let mut sum = glam::Vec4::ZERO;
    for q in window {
        let v = glam::Vec4::from(*q);
        sum += if v.dot(glam::Vec4::from(*first)) < 0.0 {
            -v
        } else {
            v
        };
    }
    if sum.length() < 1e-9 {
        *first
    } else {
        Quat::from_vec4(sum.normalize())
    }
}

/// The paper's smoothing: frames at `rate` reduced to key poses at
/// `key_rate` (the mean of each 1/key_rate window centred on the key time),
/// then squad back to `rate`.
pub fn smooth_keyframes(frames: &[Quat], rate: f64, key_rate: f64) -> Vec<Quat> {
    if frames.is_empty() {
        return Vec::new();
    }
    let duration = (frames.len() - 1) as f64 / rate;
    let keys = (duration * key_rate).ceil() as usize + 1;
    let half = 0.5 * rate / key_rate;
    let key_poses: Vec<Quat> = (0..keys)
        .map(|k| {
            let centre = k as f64 * rate / key_rate;
            let a = (centre - half).ceil().max(0.0) as usize;
            let b = ((centre + half).floor() as usize).min(frames.len() - 1);
            mean_quat(&frames[a.min(b)..=b])
        })
        .collect();
    squad_resample(&key_poses, key_rate, rate, frames.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn signs_match_design() {
        // +pitch: face down (forward axis gains -Y).
        assert!(facing(Pose::new(20.0, 0.0, 0.0).to_quat()).y < -0.3);
        // +yaw: face toward the subject's left, +X.
        assert!(facing(Pose::new(0.0, 20.0, 0.0).to_quat()).x > 0.3);
        // +roll: top of the head toward the subject's right, -X.
        assert!((Pose::new(0.0, 0.0, 20.0).to_quat() * Vec3::Y).x < -0.3);
    }

    #[test]
    fn composition_order_is_yaw_pitch_roll() {
        let p = Pose::new(30.0, 40.0, 50.0);
        let m = Mat3::from_rotation_y(40f32.to_radians())
            * Mat3::from_rotation_x(30f32.to_radians())
            * Mat3::from_rotation_z(50f32.to_radians());
        let q = p.to_quat();
        for v in [Vec3::X, Vec3::Y, Vec3::Z] {
            assert!(close(q * v, m * v));
        }
        // glam's intrinsic YXZ is the same composition.
        let g = Quat::from_euler(
            glam::EulerRot::YXZ,
            40f32.to_radians(),
            30f32.to_radians(),
            50f32.to_radians(),
        );
        assert!(q.dot(g).abs() > 1.0 - 1e-6);
    }

    #[test]
    fn euler_round_trip() {
        for pitch in [-80.0f32, -25.0, 0.0, 10.0, 60.0] {
            for yaw in [-170.0f32, -30.0, 0.0, 45.0, 120.0] {
                for roll in [-150.0f32, -5.0, 0.0, 33.0] {
                    let p = Pose::new(pitch, yaw, roll);
                    let back = Pose::from_quat(p.to_quat());
                    assert!((back.pitch - pitch).abs() < 1e-3, "{p:?} -> {back:?}");
                    assert!((back.yaw - yaw).abs() < 1e-3, "{p:?} -> {back:?}");
                    assert!((back.roll - roll).abs() < 1e-3, "{p:?} -> {back:?}");
                }
            }
        }
    }

    #[test]
    fn gimbal_lock_keeps_rotation() {
        let p = Pose::new(90.0, 20.0, 10.0);
        let back = Pose::from_quat(p.to_quat());
        assert!(p.to_quat().dot(back.to_quat()).abs() > 1.0 - 1e-5);
    }

    #[test]
    fn slerp_endpoints_and_unit_norm() {
        let a = Pose::new(10.0, -20.0, 5.0).to_quat();
        let b = Pose::new(-15.0, 30.0, 0.0).to_quat();
        assert!(slerp(a, b, 0.0).dot(a).abs() > 1.0 - 1e-6);
        assert!(slerp(a, b, 1.0).dot(b).abs() > 1.0 - 1e-6);
        for i in 0..=10 {
            let q = slerp(a, b, i as f32 / 10.0);
            assert!((q.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn squad_passes_through_keys_with_unit_norm_and_no_jumps() {
        let keys: Vec<Quat> = [
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(10.0, -5.0, 2.0),
            Pose::new(-4.0, 20.0, 0.0),
            Pose::new(3.0, 3.0, -10.0),
        ]
        .iter()
        .map(|p| p.to_quat())
        .collect();
        // Flip one key's sign: the same rotation, must not change the curve.
        let mut flipped = keys.clone();
        flipped[2] = -flipped[2];
        let out = squad_resample(&keys, 6.0, 120.0, 61);
        let out2 = squad_resample(&flipped, 6.0, 120.0, 61);
        for (k, key) in keys.iter().enumerate() {
            assert!(out[k * 20].dot(*key).abs() > 1.0 - 1e-6, "key {k}");
        }
        let mut biggest_step = 0.0f32;
        for (j, q) in out.iter().enumerate() {
            assert!((q.length() - 1.0).abs() < 1e-5);
            assert!(q.dot(out2[j]).abs() > 1.0 - 1e-6);
            if j > 0 {
                biggest_step = biggest_step.max(q.angle_between(out[j - 1]).to_degrees());
            }
        }
        // Keys ≤ 26° apart over 20 frames: no step near a jump.
        assert!(biggest_step < 3.0, "{biggest_step}");
        // C¹: sampled finely, the velocity just before and just after an
        // inner key agree (as vectors in the key's tangent space).
        let fine = squad_resample(&keys, 6.0, 60_000.0, 10_002);
        let key = fine[10_000].inverse();
        let before = quat_log(key * fine[9_999]) * -1.0;
        let after = quat_log(key * fine[10_001]);
        assert!(
            (before - after).length() < 0.01 * after.length(),
            "{before} {after}"
        );
    }

    #[test]
    fn log_and_exp_are_inverse() {
        let q = Pose::new(20.0, -35.0, 10.0).to_quat();
        assert!(quat_exp(quat_log(q)).dot(q) > 1.0 - 1e-6);
    }

    #[test]
    fn gaze_signs() {
        assert!(facing(gaze_quat(20.0, 0.0)).x > 0.3, "+yaw looks to +X");
        assert!(facing(gaze_quat(0.0, 20.0)).y > 0.3, "+pitch looks up");
    }
}
