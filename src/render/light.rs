//! Light presets: the few lighting set-ups a previz or a director asks for
//! by name (`--light`), each a key, a fill, a rim and a sky/ground ambient
//! term that the head shader reads from its globals.
//!
//! Directions are in camera space (+X to the viewer's right, +Y up, +Z
//! from the subject toward the camera) and turn with the camera, so a
//! three-quarter or profile view is lit as the preset intends rather than
//! from behind; with the default frontal camera camera space is world
//! space. Colours are linear, intensity folded in.

use glam::{Quat, Vec3};

/// A named lighting set-up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightPreset {
    /// A warm key high on the viewer's left, a cool weak fill on the
    /// right, a faint rim: a flattering portrait light (the default).
    #[default]
    Portrait,
    /// Studio three-point: a neutral key 45° to the left and 35° up, a
    /// fill at half its strength on the right, a strong back light.
    Studio,
    /// Overcast: light mostly from a bright sky, soft and shadowless.
    Soft,
    /// A hard warm light from the viewer's left side, little fill: half
    /// the face in shadow.
    Dramatic,
    /// Two back lights outlining the head, a dim front fill.
    Rim,
}

impl LightPreset {
    pub const ALL: [LightPreset; 5] = [
        LightPreset::Portrait,
        LightPreset::Studio,
        LightPreset::Soft,
        LightPreset::Dramatic,
        LightPreset::Rim,
    ];

    /// The preset's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LightPreset::Portrait => "portrait",
            LightPreset::Studio => "studio",
            LightPreset::Soft => "soft",
            LightPreset::Dramatic => "dramatic",
            LightPreset::Rim => "rim",
        }
    }

    /// The preset called `name` (case folded).
    pub fn named(name: &str) -> Option<LightPreset> {
        Self::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name.trim()))
    }

    /// The lights, in camera space.
    pub fn lights(self) -> Lights {
        let dir = |x: f32, y: f32, z: f32| Vec3::new(x, y, z).normalize();
        match self {
            LightPreset::Portrait => Lights {
                key_dir: dir(-0.5090, 0.5090, 0.6941),
                key_color: Vec3::new(1.00, 0.95, 0.88),
                specular: 0.14,
                fill_dir: dir(0.8052, 0.0537, 0.5905),
                fill_color: Vec3::new(0.38, 0.44, 0.55),
                rim_dir: dir(0.3420, 0.4397, -0.8305),
                rim_color: Vec3::new(0.55, 0.60, 0.70),
                sky: Vec3::new(0.20, 0.21, 0.24),
                ground: Vec3::new(0.10, 0.08, 0.07),
            },
            LightPreset::Studio => Lights {
                key_dir: dir(-0.58, 0.57, 0.58),
                key_color: Vec3::new(1.05, 1.02, 0.98),
                specular: 0.14,
                fill_dir: dir(0.75, 0.1, 0.65),
                fill_color: Vec3::new(0.45, 0.45, 0.46),
                rim_dir: dir(0.45, 0.55, -0.70),
                rim_color: Vec3::new(1.1, 1.1, 1.1),
                sky: Vec3::new(0.16, 0.16, 0.17),
                ground: Vec3::new(0.07, 0.07, 0.07),
            },
            LightPreset::Soft => Lights {
                key_dir: dir(-0.2, 0.85, 0.5),
                key_color: Vec3::new(0.55, 0.57, 0.60),
                specular: 0.06,
                fill_dir: dir(0.1, -0.1, 1.0),
                fill_color: Vec3::new(0.32, 0.32, 0.33),
                rim_dir: dir(0.0, 0.5, -0.85),
                rim_color: Vec3::new(0.25, 0.27, 0.30),
                sky: Vec3::new(0.42, 0.44, 0.48),
                ground: Vec3::new(0.20, 0.19, 0.18),
            },
            LightPreset::Dramatic => Lights {
                key_dir: dir(-0.97, 0.22, 0.08),
                key_color: Vec3::new(1.35, 1.20, 1.00),
                specular: 0.18,
                fill_dir: dir(0.7, 0.0, 0.7),
                fill_color: Vec3::new(0.04, 0.045, 0.06),
                rim_dir: dir(0.8, 0.3, -0.5),
                rim_color: Vec3::new(0.35, 0.40, 0.50),
                sky: Vec3::new(0.035, 0.037, 0.042),
                ground: Vec3::new(0.015, 0.013, 0.012),
            },
            LightPreset::Rim => Lights {
                key_dir: dir(-0.75, 0.35, -0.56),
                key_color: Vec3::new(0.9, 0.95, 1.05),
                specular: 0.2,
                fill_dir: dir(0.0, 0.1, 1.0),
                fill_color: Vec3::new(0.10, 0.10, 0.11),
                rim_dir: dir(0.75, 0.35, -0.56),
                rim_color: Vec3::new(1.9, 2.0, 2.2),
                sky: Vec3::new(0.05, 0.05, 0.06),
                ground: Vec3::new(0.02, 0.02, 0.02),
            },
        }
    }
}

/// A light rig in one space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lights {
    /// Unit vector toward the key light.
    pub key_dir: Vec3,
    pub key_color: Vec3,
    /// Strength of the key's highlight on skin.
    pub specular: f32,
    pub fill_dir: Vec3,
    pub fill_color: Vec3,
    /// Unit vector toward the rim (back) light.
    pub rim_dir: Vec3,
    pub rim_color: Vec3,
    /// Ambient light on surfaces facing up and down.
    pub sky: Vec3,
    pub ground: Vec3,
}

/// The eyes' catch light, in camera space: a small light 20° up and to the
/// left of the camera, as the half vector seen from straight ahead.
pub const CATCH_DIR: Vec3 = Vec3::new(-0.1219, 0.1219, 0.9850);

impl Lights {
    /// The rig turned from camera space into world space by the camera's
    /// rotation.
    pub fn turned(self, rotation: Quat) -> Lights {
        Lights {
            key_dir: rotation * self.key_dir,
            fill_dir: rotation * self.fill_dir,
            rim_dir: rotation * self.rim_dir,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_named_and_turn_with_the_camera() {
        for p in LightPreset::ALL {
            assert_eq!(LightPreset::named(p.name()), Some(p));
            let l = p.lights();
            for d in [l.key_dir, l.fill_dir, l.rim_dir] {
                assert!((d.length() - 1.0).abs() < 1e-5);
            }
        }
        assert_eq!(LightPreset::named(" Studio "), Some(LightPreset::Studio));
        assert_eq!(LightPreset::named("sunset"), None);
        // A camera orbited 90° to the subject's left (+X) carries the key,
        // on the viewer's left, with it: now from the subject's front.
        let turned = LightPreset::Portrait
            .lights()
            .turned(Quat::from_rotation_y(90f32.to_radians()));
        assert!(turned.key_dir.z > 0.4 && turned.key_dir.x > 0.6);
    }
}
