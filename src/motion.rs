//! Head-pose conventions: Euler angles ↔ rotations, and slerp resampling.
//!
//! Every stage that touches a head pose goes through this module so the one
//! convention of DESIGN.md holds everywhere:
//! `R = Ry(yaw) · Rx(pitch) · Rz(roll)` (column vectors, degrees), which
//! makes +pitch turn the face down, +yaw turn it toward the subject's left
//! (the viewer's right) and +roll tilt it toward the subject's right
//! shoulder (the viewer's left), with +Y up and the face looking along +Z.

use glam::{Mat3, Quat, Vec3};

/// A head pose in degrees, in the DESIGN.md convention.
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
    fn gaze_signs() {
        assert!(facing(gaze_quat(20.0, 0.0)).x > 0.3, "+yaw looks to +X");
        assert!(facing(gaze_quat(0.0, 20.0)).y > 0.3, "+pitch looks up");
    }
}
