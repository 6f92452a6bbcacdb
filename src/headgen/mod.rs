//! Generator of the bundled head, `assets/head.glb`.
//!
//! The head is modelled as a signed distance field (cranium, jaw, nose,
//! lips, ears, hair cap, carved eye sockets and mouth cavity, tongue),
//! polygonised by surface nets on a regular grid and coloured per vertex by
//! region. The 46 blendshapes are smooth displacement fields over the neutral
//! surface, each confined to its region (a blink rotates the upper lid over
//! the eyeball, jaw drop rotates the lower face about the jaw joint, a smile
//! pulls the lip corners up and back). Eyeballs are separate meshes on nodes
//! of their own so they can rotate for gaze; a short static neck sits below.
//!
//! Run with `cargo run --release --bin make-head` (writes `assets/head.glb`).
//! Everything is deterministic: the same source gives the same bytes, which a
//! test checks against the committed file.
//!
//! Units are metres; axes as in DESIGN.md (+Y up, face toward +Z, +X the
//! subject's left).

mod mesh;

pub use crate::face::bundled::{
    CAMERA_POSITION, CAMERA_YFOV, EYE_CENTRES, EYE_RADIUS, JAW_DROP_DEG, JAW_JOINT,
    MOUTH_STRETCH_DEG, PIVOT,
};
use mesh::surface_nets;
pub use mesh::Mesh;

use crate::face::glb::GlbBuilder;
use crate::face::mesh_normals;
use crate::face::names::SHAPE_NAMES;
use glam::{Mat3, Quat, Vec3};
use serde_json::json;

/// Grid spacing of the polygonisation (metres). 3.6 mm keeps the head near
/// 25k triangles, which lavapipe draws at over 120 frames/s; the mouth is
/// meshed open (so its slot is resolved) and closed afterwards.
pub const CELL: f32 = 0.0042;

/// Height of the lip line.
const MOUTH_Y: f32 = -0.0722;
/// How far each lip is moved apart for meshing and back after it.
const LIP_CLOSE: f32 = 0.0024;

// ---------------------------------------------------------------------------
// Distance-field primitives.

fn ellipsoid(p: Vec3, c: Vec3, r: Vec3) -> f32 {
    // Bound by Inigo Quilez: exact on the surface, good enough near it.
    let q = (p - c) / r;
    let k0 = q.length();
    let k1 = (q / r).length();
    if k1 == 0.0 {
        return -r.min_element();
    }
    k0 * (k0 - 1.0) / k1
}

fn ellipsoid_rot(p: Vec3, c: Vec3, r: Vec3, rot: Mat3) -> f32 {
    ellipsoid(rot.transpose() * (p - c) + c, c, r)
}

fn sphere(p: Vec3, c: Vec3, r: f32) -> f32 {
    (p - c).length() - r
}

fn capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.dot(ba)).clamp(0.0, 1.0);
    (pa - ba * h).length() - r
}

/// Polynomial smooth minimum (union with a fillet of size `k`).
fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}

fn smax(a: f32, b: f32, k: f32) -> f32 {
    -smin(-a, -b, k)
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Smooth bump: 1 at `c`, 0 outside the ellipsoid of radii `r`.
fn bump(p: Vec3, c: Vec3, r: Vec3) -> f32 {
    let q = ((p - c) / r).length_squared();
    if q >= 1.0 {
        0.0
    } else {
        (1.0 - q) * (1.0 - q)
    }
}

fn mirror(v: Vec3, side: f32) -> Vec3 {
    Vec3::new(v.x * side, v.y, v.z)
}

// ---------------------------------------------------------------------------
// The head's distance field, split into named parts so colouring and the
// blendshapes can ask which part a point belongs to.

struct Parts {
    skin: f32,
    upper_lip: f32,
    lower_lip: f32,
    cavity: f32,
    tongue: f32,
    nostrils: f32,
    brows: f32,
    hair: f32,
    ears: f32,
}

fn hairline(z: f32) -> f32 {
    0.058 + 0.62 * (z - 0.06)
}

fn parts(p: Vec3) -> Parts {
    let ax = Vec3::new(p.x.abs(), p.y, p.z); // mirrored for symmetric parts

    let cranium = ellipsoid(
        p,
        Vec3::new(0.0, 0.025, -0.02),
        Vec3::new(0.074, 0.092, 0.097),
    );
    let jaw = ellipsoid(
        p,
        Vec3::new(0.0, -0.055, 0.010),
        Vec3::new(0.057, 0.072, 0.062),
    );
    let chin = ellipsoid(
        p,
        Vec3::new(0.0, -0.106, 0.050),
        Vec3::new(0.022, 0.019, 0.020),
    );
    let jaw_angle = capsule(
        ax,
        Vec3::new(0.047, -0.030, -0.030),
        Vec3::new(0.036, -0.092, 0.004),
        0.009,
    );
    let cheekbone = ellipsoid(
        ax,
        Vec3::new(0.042, -0.010, 0.038),
        Vec3::new(0.021, 0.014, 0.024),
    );
    let brow_ridge = capsule(
        ax,
        Vec3::new(0.0, 0.020, 0.062),
        Vec3::new(0.040, 0.021, 0.056),
        0.011,
    );
    let mut d = smin(cranium, jaw, 0.025);
    d = smin(d, chin, 0.012);
    d = smin(d, jaw_angle, 0.02);
    d = smin(d, cheekbone, 0.015);
    d = smin(d, brow_ridge, 0.012);

    // Nose: bridge, tip, wings; nostrils carved below.
    let bridge = capsule(
        p,
        Vec3::new(0.0, 0.004, 0.064),
        Vec3::new(0.0, -0.030, 0.087),
        0.0068,
    );
    let tip = sphere(p, Vec3::new(0.0, -0.036, 0.0855), 0.0092);
    let wing = ellipsoid(
        ax,
        Vec3::new(0.0125, -0.041, 0.071),
        Vec3::new(0.0075, 0.0068, 0.0085),
    );
    d = smin(d, bridge, 0.012);
    d = smin(d, tip, 0.008);
    d = smin(d, wing, 0.006);
    let nostrils = ellipsoid(
        ax,
        Vec3::new(0.0068, -0.0465, 0.080),
        Vec3::new(0.0038, 0.0032, 0.0055),
    );
    d = smax(d, -nostrils, 0.0015);

    // Lips.
    let upper_lip = ellipsoid(
        p,
        Vec3::new(0.0, -0.0665 + LIP_CLOSE, 0.0705),
        Vec3::new(0.0255, 0.0058, 0.0095),
    );
    let lower_lip = ellipsoid(
        p,
        Vec3::new(0.0, -0.0785 - LIP_CLOSE, 0.0685),
        Vec3::new(0.0235, 0.0068, 0.0095),
    );
    d = smin(d, upper_lip, 0.006);
    d = smin(d, lower_lip, 0.006);

    // Ears, turned back a little, with a carved bowl.
    let turn = |side: f32| Mat3::from_rotation_y(side * -0.30);
    let ear_c = Vec3::new(0.074, -0.008, -0.014);
    let bowl_c = Vec3::new(0.082, -0.004, -0.010);
    let ear = ellipsoid_rot(ax, ear_c, Vec3::new(0.010, 0.031, 0.019), turn(1.0));
    let bowl = ellipsoid_rot(ax, bowl_c, Vec3::new(0.005, 0.021, 0.012), turn(1.0));
    let ears = smax(ear, -bowl, 0.003);
    d = smin(d, ears, 0.006);

    // Neck stub, ending just below the pivot (the static neck continues it).
    let neck = capsule(
        p,
        Vec3::new(0.0, -0.05, -0.026),
        Vec3::new(0.0, -0.16, -0.024),
        0.057,
    );
    let neck = smax(neck, -(p.y + 0.138), 0.004);
    d = smin(d, neck, 0.02);

    // Brows: a low ridge.
    let brows = capsule(
        ax,
        Vec3::new(0.011, 0.0215, 0.0665),
        Vec3::new(0.047, 0.0245, 0.0575),
        0.0028,
    );
    d = smin(d, brows, 0.003);

    // Hair cap above the hairline.
    let cap = ellipsoid(
        p,
        Vec3::new(0.0, 0.028, -0.021),
        Vec3::new(0.0795, 0.0985, 0.1035),
    );
    let hair = smax(cap, hairline(p.z) - p.y, 0.008);
    d = smin(d, hair, 0.005);

    // Eye sockets (almond openings where the eyeballs show).
    let socket = ellipsoid(ax, EYE_CENTRES[0], Vec3::new(0.0205, 0.0090, 0.020));
    d = smax(d, -socket, 0.0025);

    // Mouth: a slot between the lips into a cavity, with a tongue inside.
    let slot = ellipsoid(
        p,
        Vec3::new(0.0, MOUTH_Y, 0.076),
        Vec3::new(0.0262, 0.0017 + LIP_CLOSE, 0.02),
    );
    let cavity = ellipsoid(
        p,
        Vec3::new(0.0, -0.075, 0.043),
        Vec3::new(0.0235, 0.0135, 0.029),
    );
    let mouth = smin(slot, cavity, 0.004);
    d = smax(d, -mouth, 0.0015);
    let tongue = ellipsoid(
        p,
        Vec3::new(0.0, -0.0835, 0.040),
        Vec3::new(0.0165, 0.0062, 0.025),
    );
    d = smin(d, tongue, 0.003);

    Parts {
        skin: d,
        upper_lip,
        lower_lip,
        cavity: mouth,
        tongue,
        nostrils,
        brows,
        hair,
        ears,
    }
}

fn head_sdf(p: Vec3) -> f32 {
    parts(p).skin
}

pub(super) fn gradient(p: Vec3) -> Vec3 {
    let h = 1e-4;
    let dx = head_sdf(p + Vec3::X * h) - head_sdf(p - Vec3::X * h);
    let dy = head_sdf(p + Vec3::Y * h) - head_sdf(p - Vec3::Y * h);
    let dz = head_sdf(p + Vec3::Z * h) - head_sdf(p - Vec3::Z * h);
    Vec3::new(dx, dy, dz) / (2.0 * h)
}

// ---------------------------------------------------------------------------
// Regions and colours.

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Region {
    Skin,
    Lip,
    MouthInside,
    Tongue,
    Hair,
}

fn srgb(r: u8, g: u8, b: u8) -> Vec3 {
    let lin = |c: u8| {
        let c = c as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    Vec3::new(lin(r), lin(g), lin(b))
}

fn classify(p: Vec3) -> (Region, Vec3) {
    let q = parts(p);
    let near = |d: f32, tol: f32| d.abs() < tol;
    let soft = |d: f32, width: f32| smoothstep(width, width * 0.25, d);
    let skin = srgb(222, 170, 143);
    if near(q.tongue, 0.0025) && q.cavity < 0.0025 {
        return (Region::Tongue, srgb(168, 78, 80));
    }
    if q.cavity < 0.002 && p.z < 0.0745 {
        // Inside the mouth: teeth just behind the lips, darkness further in.
        let gap = 0.0017 + LIP_CLOSE;
        let dy = p.y - MOUTH_Y;
        let teeth = p.z > 0.052 && p.z < 0.066 && dy.abs() > gap - 0.0005 && dy.abs() < gap + 0.008;
        if teeth {
            return (Region::MouthInside, srgb(226, 220, 200));
        }
        let depth = smoothstep(0.07, 0.035, p.z);
        let dark = srgb(60, 14, 16).lerp(srgb(18, 4, 5), depth);
        return (Region::MouthInside, dark);
    }
    let mut color = skin;
    // A little warmer on the cheeks.
    let warm = bump(
        Vec3::new(p.x.abs(), p.y, p.z),
        Vec3::new(0.040, -0.035, 0.050),
        Vec3::new(0.025, 0.025, 0.04),
    );
    color = color.lerp(srgb(222, 150, 130), 0.5 * warm);
    let mut region = Region::Skin;
    let lip = q.upper_lip.min(q.lower_lip);
    if p.z > 0.06 {
        let t = soft(lip, 0.0016);
        if t > 0.5 {
            region = Region::Lip;
        }
        color = color.lerp(srgb(178, 92, 88), t);
    }
    if near(q.nostrils, 0.002) && p.z < 0.084 {
        color = color.lerp(srgb(90, 45, 40), 0.8);
    }
    color = color.lerp(srgb(70, 46, 32), soft(q.brows, 0.0018));
    // Lash line: darker skin at the rim of each eye opening.
    let ax = Vec3::new(p.x.abs(), p.y, p.z);
    let rim = (ax - EYE_CENTRES[0]).length();
    if rim < 0.019 && ax.z > EYE_CENTRES[0].z + 0.006 {
        color = color.lerp(srgb(60, 40, 34), 0.7 * smoothstep(0.019, 0.0155, rim));
    }
    if q.ears > 0.003 {
        let t = soft(q.hair, 0.0022);
        if t > 0.5 {
            region = Region::Hair;
        }
        color = color.lerp(srgb(52, 34, 24), t);
    }
    (region, color)
}

/// glTF vertex colours are linear; stored as normalised bytes.
fn to_rgba8(c: Vec3) -> [u8; 4] {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}

// ---------------------------------------------------------------------------
// Blendshapes as displacement fields.

/// Rotates a point about the axis through the eye centre parallel to X:
/// positive angles move it up (toward +Y over the front of the eye).
fn rotate_about_eye(p: Vec3, eye: Vec3, degrees: f32) -> Vec3 {
    let r = Quat::from_rotation_x(-degrees.to_radians());
    let rel = r * (p - eye);
    // A closing lid slides over the eyeball rather than standing off it:
    // pull it in as it turns, but never inside the eyeball.
    let pull = 0.004 * (degrees.abs() / 50.0).min(1.0);
    let min_r = EYE_RADIUS + 0.0012;
    let radius = rel.length();
    let target = if rel.z > 0.0 {
        (radius - pull).max(min_r)
    } else {
        radius
    };
    eye + rel.normalize_or(Vec3::Z) * target
}

/// Moves the lids of one eye: `upper` and `lower` in degrees of rotation
/// about the eye (positive: up). The upper lid's rim moves the full amount,
/// skin toward the brow less, so the lid stretches over the eyeball.
fn lids(p: Vec3, side: f32, upper: f32, lower: f32) -> Vec3 {
    let eye = EYE_CENTRES[if side > 0.0 { 0 } else { 1 }];
    let rel = p - eye;
    if rel.z < -0.004 || rel.length() > 0.034 {
        return Vec3::ZERO;
    }
    let across = (1.0 - (rel.x / 0.0215).powi(2)).max(0.0).sqrt();
    let radial = 1.0 - smoothstep(0.026, 0.034, rel.length());
    let front = smoothstep(-0.004, 0.004, rel.z);
    let elevation = rel.y.atan2(rel.z.max(1e-6)).to_degrees();
    let amount = if elevation >= 0.0 {
        upper * (1.0 - smoothstep(30.0, 92.0, elevation))
    } else {
        lower * (1.0 - smoothstep(-30.0, -85.0, elevation))
    };
    let angle = amount * across * radial * front;
    if angle == 0.0 {
        return Vec3::ZERO;
    }
    rotate_about_eye(p, eye, angle) - p
}

/// How much a point moves with the lower jaw (0..1).
fn jaw_weight(p: Vec3, region: Region) -> f32 {
    match region {
        Region::Tongue => 1.0,
        Region::MouthInside => smoothstep(MOUTH_Y + 0.001, MOUTH_Y - 0.002, p.y),
        _ => {
            // The split runs from the lip line back and up to the jaw joint.
            let corner_z = 0.058;
            let behind = (corner_z - p.z).max(0.0);
            let line = (MOUTH_Y + behind * 0.85).min(JAW_JOINT.y);
            let width = (0.003 + behind * 0.5).min(0.03);
            let below = smoothstep(line + width * 0.3, line - width, p.y);
            // Only the jaw moves, in front of the ear; the skull and the
            // back of the neck stay.
            let front = smoothstep(-0.035, -0.005, p.z);
            // The throat under the jaw follows only partly.
            let throat = smoothstep(-0.095, -0.125, p.y) * (1.0 - smoothstep(-0.02, 0.03, p.z));
            below * front * (1.0 - 0.8 * throat)
        }
    }
}

fn rotate_jaw(p: Vec3, region: Region, degrees: f32) -> Vec3 {
    let w = jaw_weight(p, region);
    if w == 0.0 {
        return Vec3::ZERO;
    }
    let r = Quat::from_rotation_x((degrees * w).to_radians());
    // The condyle also glides forward as the jaw opens.
    let glide = Vec3::Z * (0.0035 * w * degrees / 13.0);
    JAW_JOINT + r * (p - JAW_JOINT) - p + glide
}

fn above_mouth(p: Vec3) -> f32 {
    smoothstep(MOUTH_Y - 0.0008, MOUTH_Y + 0.0015, p.y)
}

fn below_mouth(p: Vec3) -> f32 {
    1.0 - smoothstep(MOUTH_Y - 0.0015, MOUTH_Y + 0.0008, p.y)
}

/// Displacement of neutral vertex `p` (normal `n`, region) by shape `name`
/// at full weight.
fn displacement(name: &str, p: Vec3, n: Vec3, region: Region) -> Vec3 {
    let side = if name.ends_with("_L") {
        1.0
    } else if name.ends_with("_R") {
        -1.0
    } else {
        0.0
    };
    let m = |v: Vec3| mirror(v, side);
    let v3 = Vec3::new;
    let corner = m(v3(0.025, MOUTH_Y, 0.061));
    let corner_r = v3(0.019, 0.017, 0.03);
    let lips_zone = v3(0.0, MOUTH_Y, 0.07);
    let is_mouth_surface = matches!(region, Region::Lip | Region::Skin | Region::MouthInside);
    let base = name.split('_').next().unwrap_or("");
    match base {
        "AU1" => {
            m(v3(0.0, 0.0065, 0.0005)) * bump(p, m(v3(0.013, 0.025, 0.066)), v3(0.015, 0.017, 0.03))
        }
        "AU2" => {
            m(v3(0.0, 0.0065, 0.0)) * bump(p, m(v3(0.043, 0.023, 0.056)), v3(0.017, 0.017, 0.03))
        }
        "AU4" => {
            m(v3(-0.0025, -0.0050, 0.0012))
                * bump(p, m(v3(0.024, 0.022, 0.062)), v3(0.028, 0.019, 0.03))
        }
        "AU5" => lids(p, side, 9.0, -3.0),
        "AU6" => {
            m(v3(0.0, 0.0045, 0.0008)) * bump(p, m(v3(0.036, -0.022, 0.052)), v3(0.024, 0.02, 0.03))
                + lids(p, side, 0.0, 8.0)
        }
        "AU7" => lids(p, side, -9.0, 11.0),
        "AU45" => lids(p, side, -56.0, 7.0),
        "AU9" => {
            m(v3(0.0, 0.0035, -0.0008))
                * bump(p, m(v3(0.012, -0.022, 0.072)), v3(0.014, 0.02, 0.025))
                + m(v3(0.0, 0.0015, 0.0))
                    * bump(p, m(v3(0.01, -0.064, 0.074)), v3(0.014, 0.01, 0.02))
        }
        "AU38" => {
            let s = p.x.signum();
            v3(s * 0.0022, 0.0, 0.0)
                * bump(
                    v3(p.x.abs(), p.y, p.z),
                    v3(0.0135, -0.042, 0.073),
                    v3(0.01, 0.009, 0.012),
                )
        }
        "AU10" => {
            m(v3(0.0, 0.0048, 0.0012))
                * bump(p, m(v3(0.011, -0.066, 0.074)), v3(0.015, 0.011, 0.025))
                * above_mouth(p)
        }
        "AU12" => m(v3(0.0050, 0.0070, -0.0045)) * bump(p, corner, corner_r),
        "AU14" => {
            m(v3(0.0012, 0.0008, -0.0045)) * bump(p, corner, v3(0.014, 0.012, 0.03))
                + m(v3(0.0, 0.0, -0.002))
                    * bump(p, m(v3(0.032, -0.074, 0.052)), v3(0.008, 0.008, 0.02))
        }
        "AU15" => m(v3(0.0012, -0.0060, 0.0)) * bump(p, corner, corner_r),
        "AU16" => {
            m(v3(0.0, -0.0052, 0.0018))
                * bump(p, m(v3(0.011, -0.080, 0.071)), v3(0.016, 0.012, 0.025))
                * below_mouth(p)
        }
        "AU17" => {
            v3(0.0, 0.0045, 0.0022) * bump(p, v3(0.0, -0.100, 0.062), v3(0.03, 0.028, 0.04))
                + v3(0.0, 0.0022, 0.0022)
                    * bump(p, v3(0.0, -0.080, 0.072), v3(0.022, 0.01, 0.025))
                    * below_mouth(p)
        }
        "AU18" => {
            let w = bump(p, lips_zone, v3(0.036, 0.02, 0.035));
            v3(-p.x * 0.30, 0.0, 0.008) * w
        }
        "AU19" => {
            if region == Region::Tongue {
                v3(0.0, -0.003, 0.021) * smoothstep(0.012, 0.062, p.z)
            } else {
                Vec3::ZERO
            }
        }
        "AU20" => m(v3(0.0068, -0.0018, -0.0022)) * bump(p, corner, corner_r),
        "AU22" => {
            let w = bump(p, lips_zone, v3(0.034, 0.02, 0.035));
            (v3(-p.x * 0.18, 0.0, 0.0055) + v3(0.0, 0.0032, 0.0) * above_mouth(p)
                - v3(0.0, 0.0034, 0.0) * below_mouth(p))
                * w
        }
        "AU23" => {
            let w = bump(p, lips_zone, v3(0.03, 0.014, 0.03));
            (v3(0.0, -0.0015, -0.0018) * above_mouth(p) + v3(0.0, 0.0015, -0.0018) * below_mouth(p))
                * w
        }
        "AU24" => {
            let w = bump(p, lips_zone, v3(0.032, 0.016, 0.03));
            (v3(0.0, -0.0020, -0.001) * above_mouth(p) + v3(0.0, 0.0024, -0.001) * below_mouth(p))
                * w
        }
        "AU25" => {
            if !is_mouth_surface {
                return Vec3::ZERO;
            }
            let w = bump(p, lips_zone, v3(0.03, 0.016, 0.035));
            (v3(0.0, 0.0028, 0.0) * above_mouth(p) - v3(0.0, 0.0040, 0.0) * below_mouth(p)) * w
        }
        "AU26" => rotate_jaw(p, region, JAW_DROP_DEG),
        "AU27" => {
            rotate_jaw(p, region, MOUTH_STRETCH_DEG)
                + v3(-p.x * 0.12, 0.0, 0.0) * bump(p, lips_zone, v3(0.034, 0.03, 0.04))
        }
        "AU28" => {
            let w = bump(p, lips_zone, v3(0.03, 0.015, 0.025));
            (v3(0.0, -0.0015, -0.0055) * above_mouth(p) + v3(0.0, 0.0015, -0.0055) * below_mouth(p))
                * w
        }
        "AU29" => v3(0.0, 0.0, 0.0060) * jaw_weight(p, region),
        "AU30" => m(v3(0.0070, 0.0, 0.0)) * jaw_weight(p, region),
        "AU33" => {
            let w = bump(
                v3(p.x.abs(), p.y, p.z),
                v3(0.040, -0.062, 0.040),
                v3(0.026, 0.028, 0.034),
            );
            n * (0.0065 * w)
        }
        "AU35" => {
            let w = bump(
                v3(p.x.abs(), p.y, p.z),
                v3(0.042, -0.052, 0.040),
                v3(0.02, 0.022, 0.03),
            );
            n * (-0.0050 * w)
        }
        "MouthLeft" | "MouthRight" => {
            let s = if base == "MouthLeft" { 1.0 } else { -1.0 };
            v3(0.0075 * s, 0.0, 0.0) * bump(p, lips_zone, v3(0.042, 0.024, 0.045))
        }
        _ => Vec3::ZERO,
    }
}

// ---------------------------------------------------------------------------
// Other parts: eyeballs and the static neck.

fn eyeball() -> (Mesh, Vec<[u8; 4]>) {
    let rings = 22;
    let segments = 30;
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    let sclera = srgb(236, 230, 222);
    let iris = srgb(78, 104, 128);
    let pupil = srgb(8, 8, 10);
    // Polar angle from the front (+Z); rings are denser at the front so the
    // iris and pupil edges stay crisp.
    for r in 0..=rings {
        let t = r as f32 / rings as f32;
        let theta = std::f32::consts::PI * t.powf(1.6);
        let deg = theta.to_degrees();
        let color = if deg < 12.0 {
            pupil
        } else if deg < 14.0 {
            pupil.lerp(iris, (deg - 12.0) / 2.0)
        } else if deg < 29.0 {
            iris
        } else if deg < 31.0 {
            iris.lerp(sclera, (deg - 29.0) / 2.0)
        } else {
            sclera
        };
        for s in 0..segments {
            let phi = s as f32 / segments as f32 * std::f32::consts::TAU;
            let dir = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            positions.push(dir * EYE_RADIUS);
            colors.push(to_rgba8(color));
        }
    }
    let mut indices = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = (r * segments + s) as u32;
            let b = (r * segments + (s + 1) % segments) as u32;
            let c = a + segments as u32;
            let d = b + segments as u32;
            if r > 0 {
                indices.extend_from_slice(&[a, b, c]);
            }
            if r + 1 < rings {
                indices.extend_from_slice(&[b, d, c]);
            }
        }
    }
    let normals = positions.iter().map(|p| p.normalize()).collect();
    // Outward winding: check one triangle and flip all if needed.
    let mut mesh = Mesh {
        positions,
        normals,
        indices,
    };
    orient_outward(&mut mesh);
    (mesh, colors)
}

fn orient_outward(mesh: &mut Mesh) {
    for t in mesh.indices.chunks_exact_mut(3) {
        let (a, b, c) = (
            mesh.positions[t[0] as usize],
            mesh.positions[t[1] as usize],
            mesh.positions[t[2] as usize],
        );
        let n = (b - a).cross(c - a);
        let out =
            mesh.normals[t[0] as usize] + mesh.normals[t[1] as usize] + mesh.normals[t[2] as usize];
        if n.dot(out) < 0.0 {
            t.swap(1, 2);
        }
    }
}

/// The static neck, in world coordinates: an elliptic tube from inside the
/// head down past the bottom of the default view.
fn neck() -> (Mesh, Vec<[u8; 4]>) {
    let rings = 12;
    let segments = 40;
    let (top, bottom) = (-0.085f32, -0.30f32);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for r in 0..=rings {
        let t = r as f32 / rings as f32;
        let y = top + (bottom - top) * t;
        let flare = 1.0 + 0.18 * smoothstep(-0.20, -0.30, y);
        let (rx, rz) = (0.0545 * flare, 0.051 * flare);
        for s in 0..segments {
            let phi = s as f32 / segments as f32 * std::f32::consts::TAU;
            let (c, sn) = (phi.cos(), phi.sin());
            positions.push(Vec3::new(rx * c, y, -0.025 + rz * sn));
            normals.push(Vec3::new(c / rx, 0.0, sn / rz).normalize());
        }
    }
    let mut indices = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = (r * segments + s) as u32;
            let b = (r * segments + (s + 1) % segments) as u32;
            indices.extend_from_slice(&[
                a,
                b,
                a + segments as u32,
                b,
                b + segments as u32,
                a + segments as u32,
            ]);
        }
    }
    let colors = vec![to_rgba8(srgb(214, 160, 134)); positions.len()];
    let mut mesh = Mesh {
        positions,
        normals,
        indices,
    };
    orient_outward(&mut mesh);
    (mesh, colors)
}

// ---------------------------------------------------------------------------
// Assembly.

/// Moves the lips of the mesh (meshed apart) together until they nearly
/// touch: upper lip down, lower lip up, fading out around the mouth.
fn close_mouth(p: Vec3) -> Vec3 {
    let q = ((p - Vec3::new(0.0, MOUTH_Y, 0.07)) / Vec3::new(0.034, 0.022, 0.045)).length_squared();
    let w = 1.0 - smoothstep(0.55, 1.0, q);
    let side = ((p.y - MOUTH_Y) / 0.002).clamp(-1.0, 1.0);
    Vec3::new(0.0, -side * (LIP_CLOSE + 0.0012) * w, 0.0)
}

/// One blendshape: the vertices it moves and by how much.
pub struct Target {
    pub name: &'static str,
    pub indices: Vec<u32>,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

/// The generated head, before packing (positions relative to [`PIVOT`]).
pub struct Head {
    pub mesh: Mesh,
    pub colors: Vec<[u8; 4]>,
    pub targets: Vec<Target>,
}

/// Builds the head mesh and its 46 blendshapes.
pub fn build_head() -> Head {
    let lo = Vec3::new(-0.098, -0.15, -0.135);
    let hi = Vec3::new(0.098, 0.135, 0.110);
    let mut mesh = surface_nets(head_sdf, lo, hi, CELL);
    let classes: Vec<(Region, Vec3)> = mesh.positions.iter().map(|p| classify(*p)).collect();
    let colors = classes.iter().map(|(_, c)| to_rgba8(*c)).collect();
    // Close the mouth that was meshed open, carrying the normals along.
    let open_normals = mesh_normals(&mesh.positions, &mesh.indices);
    for p in &mut mesh.positions {
        *p += close_mouth(*p);
    }
    let neutral_mesh_normals = mesh_normals(&mesh.positions, &mesh.indices);
    for ((n, open), closed) in mesh
        .normals
        .iter_mut()
        .zip(&open_normals)
        .zip(&neutral_mesh_normals)
    {
        *n = (*n + (*closed - *open)).normalize_or(Vec3::Y);
    }
    let mut targets = Vec::new();
    for name in SHAPE_NAMES {
        let moved: Vec<Vec3> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .zip(&classes)
            .map(|((p, n), (region, _))| *p + displacement(name, *p, *n, *region))
            .collect();
        let moved_normals = mesh_normals(&moved, &mesh.indices);
        let mut t = Target {
            name,
            indices: Vec::new(),
            positions: Vec::new(),
            normals: Vec::new(),
        };
        for i in 0..moved.len() {
            let dp = moved[i] - mesh.positions[i];
            let dn = moved_normals[i] - neutral_mesh_normals[i];
            if dp.length() > 2e-6 || dn.length() > 2e-3 {
                t.indices.push(i as u32);
                t.positions.push(dp);
                t.normals.push(dn);
            }
        }
        targets.push(t);
    }
    for p in &mut mesh.positions {
        *p -= PIVOT;
    }
    Head {
        mesh,
        colors,
        targets,
    }
}

fn arr(v: &[Vec3]) -> Vec<[f32; 3]> {
    v.iter().map(|v| v.to_array()).collect()
}

fn primitive(b: &mut GlbBuilder, mesh: &Mesh, colors: &[[u8; 4]]) -> serde_json::Value {
    let pos = b.vec3(&arr(&mesh.positions), true);
    let nrm = b.vec3(&arr(&mesh.normals), false);
    let col = b.rgba8(colors);
    let idx = b.indices(&mesh.indices);
    json!({
        "attributes": { "POSITION": pos, "NORMAL": nrm, "COLOR_0": col },
        "indices": idx,
        "material": 0,
        "mode": 4,
    })
}

/// Packs the head, eyes, neck and camera as GLB bytes.
pub fn head_glb(head: &Head) -> Vec<u8> {
    let mut b = GlbBuilder::default();
    let mut head_prim = primitive(&mut b, &head.mesh, &head.colors);
    let count = head.mesh.positions.len();
    let targets: Vec<_> = head
        .targets
        .iter()
        .map(|t| {
            let p = b.sparse_vec3(count, &t.indices, &arr(&t.positions));
            let n = b.sparse_vec3(count, &t.indices, &arr(&t.normals));
            json!({ "POSITION": p, "NORMAL": n })
        })
        .collect();
    head_prim["targets"] = json!(targets);
    let (eye_mesh, eye_colors) = eyeball();
    let eye_prim = primitive(&mut b, &eye_mesh, &eye_colors);
    let (neck_mesh, neck_colors) = neck();
    let neck_prim = primitive(&mut b, &neck_mesh, &neck_colors);
    let names: Vec<&str> = head.targets.iter().map(|t| t.name).collect();
    let eye_l = EYE_CENTRES[0] - PIVOT;
    let eye_r = EYE_CENTRES[1] - PIVOT;
    let doc = json!({
        "asset": {
            "version": "2.0",
            "generator": "headmotion make-head",
            "copyright": "headmotion contributors, generated procedurally",
        },
        "scene": 0,
        "scenes": [{ "name": "Scene", "nodes": [0, 4, 5] }],
        "nodes": [
            { "name": "HeadPivot", "translation": PIVOT.to_array(), "children": [1, 2, 3] },
            { "name": "Head", "mesh": 0 },
            { "name": "Eye_L", "mesh": 1, "translation": eye_l.to_array() },
            { "name": "Eye_R", "mesh": 1, "translation": eye_r.to_array() },
            { "name": "Neck", "mesh": 2 },
            { "name": "Camera", "camera": 0, "translation": CAMERA_POSITION.to_array() },
        ],
        "meshes": [
            {
                "name": "Head",
                "primitives": [head_prim],
                "weights": vec![0.0; names.len()],
                "extras": { "targetNames": names },
            },
            { "name": "Eye", "primitives": [eye_prim] },
            { "name": "Neck", "primitives": [neck_prim] },
        ],
        "materials": [{
            "name": "Skin",
            "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.6,
            },
        }],
        "cameras": [{
            "name": "Camera",
            "type": "perspective",
            "perspective": { "yfov": CAMERA_YFOV, "aspectRatio": 1.0, "znear": 0.05, "zfar": 5.0 },
        }],
    });
    b.finish(doc)
}
