//! Golden images of posed stills, and the rotation signs of docs/DESIGN.md read
//! back from the rendered pixels.
//!
//! Goldens live in `tests/golden/`. A missing golden fails; `UPDATE_GOLDEN=1`
//! rewrites them. On a failure `NAME-actual.png` and `NAME-difference.png`
//! (FLIP error map) are written beside the golden.

mod common;

use headmotion::compare::flip_images;
use headmotion::face::Shape;
use headmotion::motion::Pose;
use headmotion::render::{Background, Frame, FrameInput, LightPreset, RenderConfig, Renderer};
use image::RgbaImage;
use std::path::PathBuf;

const SIZE: u32 = 256;

fn config(msaa: u32, background: Background) -> RenderConfig {
    RenderConfig {
        width: SIZE,
        height: SIZE,
        msaa,
        background,
        ..Default::default()
    }
}

fn weights(pairs: &[(&str, f32)]) -> [f32; 46] {
    let mut w = [0.0; 46];
    for (n, v) in pairs {
        w[Shape::named(n).unwrap()] = *v;
    }
    w
}

fn posed(pitch: f32, yaw: f32, roll: f32) -> FrameInput {
    FrameInput {
        pose: Pose::new(pitch, yaw, roll),
        ..Default::default()
    }
}

fn to_image(f: Frame) -> RgbaImage {
    RgbaImage::from_raw(f.width, f.height, f.rgba).unwrap()
}

/// One golden: name, input, MSAA, background, light preset, camera orbit
/// (yaw, pitch), FLIP limits (mean, p99).
struct Golden {
    name: &'static str,
    input: FrameInput,
    msaa: u32,
    background: Background,
    light: LightPreset,
    orbit: (f32, f32),
    max_mean: f32,
    max_p99: f32,
}

fn goldens() -> Vec<Golden> {
    let solid = Background::Solid([40, 44, 52]);
    // lavapipe is deterministic, so the same Mesa gives zero error; the
    // limits leave room for other rasterisers' edge rounding only.
    let g = |name, input, max_mean, max_p99| Golden {
        name,
        input,
        msaa: 1,
        background: solid.clone(),
        light: LightPreset::Portrait,
        orbit: (0.0, 0.0),
        max_mean,
        max_p99,
    };
    let lit = |name, light| Golden {
        light,
        ..g(name, FrameInput::default(), 0.002, 0.02)
    };
    let orbited = |name, orbit, input| Golden {
        orbit,
        ..g(name, input, 0.002, 0.02)
    };
    vec![
        lit("light-studio", LightPreset::Studio),
        lit("light-soft", LightPreset::Soft),
        lit("light-dramatic", LightPreset::Dramatic),
        lit("light-rim", LightPreset::Rim),
        orbited("camera-three-quarter", (40.0, 10.0), FrameInput::default()),
        orbited("camera-profile", (-90.0, 0.0), FrameInput::default()),
        Golden {
            background: Background::Gradient {
                top: [92, 100, 116],
                bottom: [24, 26, 31],
            },
            ..g(
                "jaw-drop-gradient",
                FrameInput {
                    pose: Pose::new(0.0, 20.0, 0.0),
                    weights: weights(&[("AU26_JawDrop", 0.4)]),
                    ..Default::default()
                },
                0.002,
                0.02,
            )
        },
        g("neutral", FrameInput::default(), 0.002, 0.02),
        g("pitch-pos25", posed(25.0, 0.0, 0.0), 0.002, 0.02),
        g("pitch-neg25", posed(-25.0, 0.0, 0.0), 0.002, 0.02),
        g("yaw-pos25", posed(0.0, 25.0, 0.0), 0.002, 0.02),
        g("yaw-neg25", posed(0.0, -25.0, 0.0), 0.002, 0.02),
        g("roll-pos25", posed(0.0, 0.0, 25.0), 0.002, 0.02),
        g("roll-neg25", posed(0.0, 0.0, -25.0), 0.002, 0.02),
        g("combo", posed(10.0, -20.0, 8.0), 0.002, 0.02),
        g(
            "jaw-drop",
            FrameInput {
                weights: weights(&[("AU26_JawDrop", 1.0)]),
                ..Default::default()
            },
            0.002,
            0.02,
        ),
        g(
            "blink",
            FrameInput {
                weights: weights(&[("AU45_Blink_L", 1.0), ("AU45_Blink_R", 1.0)]),
                ..Default::default()
            },
            0.002,
            0.02,
        ),
        g(
            "smile",
            FrameInput {
                weights: weights(&[
                    ("AU12_LipCornerPuller_L", 1.0),
                    ("AU12_LipCornerPuller_R", 1.0),
                ]),
                ..Default::default()
            },
            0.002,
            0.02,
        ),
        g(
            "gaze",
            FrameInput {
                gaze: (20.0, 10.0),
                ..Default::default()
            },
            0.002,
            0.02,
        ),
        Golden {
            msaa: 4,
            ..g("msaa4", posed(5.0, 15.0, 0.0), 0.002, 0.02)
        },
        Golden {
            msaa: 4,
            background: Background::Transparent,
            ..g("transparent", posed(0.0, 10.0, 0.0), 0.002, 0.02)
        },
    ]
}

#[test]
fn golden_stills() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let update = std::env::var("UPDATE_GOLDEN").as_deref() == Ok("1");
    let mut failures = Vec::new();
    type Key = (u32, Background, LightPreset, (f32, f32));
    let mut current: Option<(Key, Renderer)> = None;
    for g in goldens() {
        let key = (g.msaa, g.background.clone(), g.light, g.orbit);
        let reuse = matches!(&current, Some((k, _)) if *k == key);
        if !reuse {
            let mut rig = common::bundled_rig();
            let (lo, hi) = rig.framing_box(headmotion::face::Framing::Head);
            rig.camera = rig.camera.orbited((lo + hi) * 0.5, g.orbit.0, g.orbit.1);
            let config = RenderConfig {
                light: g.light,
                ..config(g.msaa, g.background)
            };
            let Some(r) = common::renderer(rig, config) else {
                return;
            };
            current = Some((key, r));
        }
        let renderer = &mut current.as_mut().unwrap().1;
        let actual = to_image(renderer.render_frame(&g.input).unwrap());
        let path = dir.join(format!("{}.png", g.name));
        if update {
            actual.save(&path).unwrap();
            continue;
        }
        let Ok(expected) = image::open(&path).map(|i| i.to_rgba8()) else {
            failures.push(format!(
                "{}: golden {} is missing (UPDATE_GOLDEN=1 writes it)",
                g.name,
                path.display()
            ));
            continue;
        };
        let (score, diff) = flip_images(&expected, &actual);
        if score.mean > g.max_mean || score.p99 > g.max_p99 {
            actual
                .save(dir.join(format!("{}-actual.png", g.name)))
                .unwrap();
            diff.save(dir.join(format!("{}-difference.png", g.name)))
                .unwrap();
            failures.push(format!(
                "{}: FLIP mean {:.5} (limit {}), p99 {:.5} (limit {})",
                g.name, score.mean, g.max_mean, score.p99, g.max_p99
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden mismatches:\n{}",
        failures.join("\n")
    );
}

/// Centroids (x, y) of the irises in the image, image-left eye first: iris
/// pixels are the only clearly blue ones on a transparent background.
fn iris_centroids(img: &RgbaImage) -> [(f32, f32); 2] {
    let blue: Vec<(f32, f32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p[3] == 255 && p[2] as i32 > p[0] as i32 + 30 && p[2] > p[1])
        .map(|(x, y, _)| (x as f32, y as f32))
        .collect();
    assert!(
        blue.len() > 20,
        "irises not found ({} blue pixels)",
        blue.len()
    );
    let mid = blue.iter().map(|p| p.0).sum::<f32>() / blue.len() as f32;
    let mean = |pts: Vec<&(f32, f32)>| {
        let n = pts.len().max(1) as f32;
        (
            pts.iter().map(|p| p.0).sum::<f32>() / n,
            pts.iter().map(|p| p.1).sum::<f32>() / n,
        )
    };
    [
        mean(blue.iter().filter(|p| p.0 < mid).collect()),
        mean(blue.iter().filter(|p| p.0 >= mid).collect()),
    ]
}

#[test]
fn rotation_signs_from_pixels() {
    let Some(mut r) = common::renderer(common::bundled_rig(), config(1, Background::Transparent))
    else {
        return;
    };
    let mut eyes = |input: FrameInput| iris_centroids(&to_image(r.render_frame(&input).unwrap()));
    let centre = |e: [(f32, f32); 2]| ((e[0].0 + e[1].0) / 2.0, (e[0].1 + e[1].1) / 2.0);
    let neutral = eyes(FrameInput::default());
    let n = centre(neutral);
    // Neutral: level eyes, left-right symmetric about the image centre.
    assert!((neutral[0].1 - neutral[1].1).abs() < 1.0, "{neutral:?}");
    assert!((n.0 - SIZE as f32 / 2.0).abs() < 2.0, "{neutral:?}");

    // +yaw turns the face toward the subject's left = the image's right.
    let yaw_pos = centre(eyes(posed(0.0, 20.0, 0.0)));
    let yaw_neg = centre(eyes(posed(0.0, -20.0, 0.0)));
    assert!(
        yaw_pos.0 > n.0 + 5.0,
        "+yaw: eyes at x {} vs neutral {}",
        yaw_pos.0,
        n.0
    );
    assert!(
        yaw_neg.0 < n.0 - 5.0,
        "-yaw: eyes at x {} vs neutral {}",
        yaw_neg.0,
        n.0
    );

    // +pitch turns the face down: the eyes move down the image (y grows).
    let pitch_pos = centre(eyes(posed(20.0, 0.0, 0.0)));
    let pitch_neg = centre(eyes(posed(-20.0, 0.0, 0.0)));
    assert!(
        pitch_pos.1 > n.1 + 5.0,
        "+pitch: eyes at y {} vs neutral {}",
        pitch_pos.1,
        n.1
    );
    assert!(
        pitch_neg.1 < n.1 - 5.0,
        "-pitch: eyes at y {} vs neutral {}",
        pitch_neg.1,
        n.1
    );

    // +roll tilts the head toward the subject's right shoulder (the image's
    // left): the head turns counter-clockwise on screen, so the image-right
    // eye rises above the image-left one, and both move left.
    let roll = eyes(posed(0.0, 0.0, 20.0));
    assert!(roll[1].1 < roll[0].1 - 3.0, "+roll: eyes {roll:?}");
    assert!(centre(roll).0 < n.0 - 3.0, "+roll: eyes {roll:?}");
    let roll_neg = eyes(posed(0.0, 0.0, -20.0));
    assert!(
        roll_neg[1].1 > roll_neg[0].1 + 3.0,
        "-roll: eyes {roll_neg:?}"
    );

    // Gaze: +yaw looks toward the subject's left (image right), +pitch up.
    let gaze_right = centre(eyes(FrameInput {
        gaze: (25.0, 0.0),
        ..Default::default()
    }));
    assert!(
        gaze_right.0 > n.0 + 2.0,
        "gaze +yaw: {gaze_right:?} vs {n:?}"
    );
    let gaze_up = centre(eyes(FrameInput {
        gaze: (0.0, 20.0),
        ..Default::default()
    }));
    assert!(gaze_up.1 < n.1 - 1.5, "gaze +pitch: {gaze_up:?} vs {n:?}");
}

#[test]
fn blendshapes_change_their_region_only() {
    let Some(mut r) = common::renderer(common::bundled_rig(), config(1, Background::Transparent))
    else {
        return;
    };
    let neutral = to_image(r.render_frame(&FrameInput::default()).unwrap());
    let eyes = iris_centroids(&neutral);
    let eye_y = (eyes[0].1 + eyes[1].1) / 2.0;
    // A pixel changed visibly: by more than 8 levels in a channel (the
    // scanned shapes also move the skin far from their region by hundredths
    // of a millimetre, which shifts its shading by a level or two).
    let differs = |a: &image::Rgba<u8>, b: &image::Rgba<u8>| {
        a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 8)
    };
    // Rows that changed between neutral and a shape.
    let changed_rows = |img: &RgbaImage| -> Vec<u32> {
        (0..SIZE)
            .filter(|&y| (0..SIZE).any(|x| differs(img.get_pixel(x, y), neutral.get_pixel(x, y))))
            .collect()
    };
    let mut render = |pairs: &[(&str, f32)]| {
        to_image(
            r.render_frame(&FrameInput {
                weights: weights(pairs),
                ..Default::default()
            })
            .unwrap(),
        )
    };
    // A blink hides the irises and changes nothing at the mouth (about 55
    // pixels below the eyes at this size).
    let blink = render(&[("AU45_Blink_L", 1.0), ("AU45_Blink_R", 1.0)]);
    let blue = blink
        .pixels()
        .filter(|p| p[3] == 255 && p[2] as i32 > p[0] as i32 + 30 && p[2] > p[1])
        .count();
    assert!(blue < 5, "a full blink leaves {blue} iris pixels visible");
    let rows = changed_rows(&blink);
    assert!(
        rows.iter().all(|&y| (y as f32) < eye_y + 40.0),
        "blink changed rows {rows:?}"
    );
    // Jaw drop opens the mouth (teeth appear) and moves the chin down;
    // the eyes stay.
    // (With the lips parted, as speech has them: the jaw alone opens
    // onto the tongue, the lips over the teeth.)
    let jaw = render(&[("AU26_JawDrop", 1.0), ("AU25_LipsPart", 1.0)]);
    // Around the eyes (a box over both), nearly nothing moves.
    let (x0, x1) = ((eyes[0].0 - 12.0) as u32, (eyes[1].0 + 12.0) as u32);
    let (y0, y1) = ((eye_y - 15.0) as u32, (eye_y + 10.0) as u32);
    // At most a few pixels at the lid corners (the scanned jaw stretches
    // the cheek up to the lower lids).
    let moved_near_eyes = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| differs(jaw.get_pixel(x, y), neutral.get_pixel(x, y)))
        .count();
    assert!(
        moved_near_eyes <= 6,
        "jaw drop changed {moved_near_eyes} pixels around the eyes"
    );
    let rows = changed_rows(&jaw);
    assert!(
        rows.iter().any(|&y| (y as f32) > eye_y + 60.0),
        "jaw drop moved nothing below the mouth"
    );
    // The inside of the mouth shows: teeth (pale and nearly grey: every
    // channel over 130, within 45 of each other; they are shaded ivory,
    // not white) or the dark behind them.
    let inside = |img: &RgbaImage| {
        img.pixels()
            .filter(|p| {
                let (lo, hi) = (
                    p.0[..3].iter().min().unwrap(),
                    p.0[..3].iter().max().unwrap(),
                );
                p[3] == 255 && ((p[0] < 60 && p[1] < 35) || (*lo > 130 && hi - lo < 45))
            })
            .count()
    };
    assert!(
        inside(&jaw) > inside(&neutral) + 60,
        "jaw drop: mouth interior {} vs {}",
        inside(&jaw),
        inside(&neutral)
    );
    // One-sided shapes change one side of the image: _L is the subject's
    // left, the image's right.
    let smile_l = render(&[("AU12_LipCornerPuller_L", 1.0)]);
    let (mut left, mut right) = (0, 0);
    for (x, y, p) in smile_l.enumerate_pixels() {
        if differs(p, neutral.get_pixel(x, y)) {
            if x < SIZE / 2 {
                left += 1;
            } else {
                right += 1;
            }
        }
    }
    assert!(
        right > 20 && right > 4 * left,
        "smile_L changed {left} pixels left, {right} right"
    );
}

/// The level of detail draws fewer triangles at smaller sizes and stays
/// close to the full mesh: at 512×512 (the most simplified of the sizes
/// here) the bundled head with `lod_pixels` 0.5 against every triangle, in
/// a turned pose with the jaw open and a blink under way. Without the hair:
/// its strands, a pattern finer than a pixel on shells that follow the
/// simplified triangles, turn any sub-pixel shift of the scalp into
/// differing pixels, which measures the strands rather than the mesh.
#[test]
fn level_of_detail_is_close_to_the_full_mesh() {
    let rig = common::bundled_rig();
    let full_count = rig.triangle_count();
    let at = |width, height, lod_pixels| RenderConfig {
        width,
        height,
        lod_pixels,
        hair: false,
        ..Default::default()
    };
    let Some(mut full) = common::renderer(rig.clone(), at(512, 512, 0.0)) else {
        return;
    };
    let mut lod = Renderer::new(rig.clone(), at(512, 512, 0.5)).unwrap();
    let hd = Renderer::new(rig, at(1920, 1080, 0.5)).unwrap();
    assert_eq!(full.drawn_triangles(), full_count);
    assert!(
        lod.drawn_triangles() * 10 < full_count * 7,
        "512²: {} of {full_count} triangles",
        lod.drawn_triangles()
    );
    assert!(hd.drawn_triangles() > lod.drawn_triangles() && hd.drawn_triangles() < full_count);
    let mut input = posed(8.0, 22.0, -5.0);
    input.weights = weights(&[
        ("AU26_JawDrop", 0.6),
        ("AU25_LipsPart", 1.0),
        ("AU45_Blink_L", 0.5),
        ("AU45_Blink_R", 0.5),
    ]);
    let a = to_image(full.render_frame(&input).unwrap());
    let b = to_image(lod.render_frame(&input).unwrap());
    let (score, _) = flip_images(&a, &b);
    assert!(score.mean < 0.015 && score.p99 < 0.15, "{score:?}");
}

/// Where nothing is blended or multisampled the shader encodes sRGB into a
/// plain target (cheaper on lavapipe); elsewhere the sRGB target does. The
/// two agree: the background exactly, the skin inside the forehead and
/// cheeks (no edges there for MSAA to change) within one code.
#[test]
fn shader_and_target_srgb_encoding_agree() {
    let solid = Background::Solid([40, 44, 52]);
    // Every triangle in both (MSAA halves the level of detail's bound).
    let full = |msaa| RenderConfig {
        lod_pixels: 0.0,
        ..config(msaa, solid.clone())
    };
    let Some(mut plain) = common::renderer(common::bundled_rig(), full(1)) else {
        return;
    };
    let mut srgb = Renderer::new(common::bundled_rig(), full(4)).unwrap();
    let input = posed(0.0, 10.0, 0.0);
    let a = to_image(plain.render_frame(&input).unwrap());
    let b = to_image(srgb.render_frame(&input).unwrap());
    assert_eq!(a.get_pixel(2, 2).0, [40, 44, 52, 255]);
    assert_eq!(b.get_pixel(2, 2).0, [40, 44, 52, 255]);
    let mut worst = 0;
    let mut skin = 0;
    for (x0, y0) in [(112, 48), (98, 132), (160, 140)] {
        for y in y0..y0 + 10 {
            for x in x0..x0 + 10 {
                let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
                if p[0] > 120 {
                    skin += 1;
                }
                for c in 0..3 {
                    worst = worst.max((p[c] as i32 - q[c] as i32).abs());
                }
            }
        }
    }
    assert_eq!(skin, 300, "the regions are not all skin");
    assert!(worst <= 1, "codes differ by {worst}");
}
