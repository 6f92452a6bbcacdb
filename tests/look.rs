//! The look of the bundled head read from its pixels: the pupil stays dark
//! however the eye turns, the mouth darkens with depth and stays dark
//! through the slit of a jaw drop, the open mouth's front teeth stay lit,
//! the upper lip shades the top of the teeth, and the light presets, the
//! orbiting camera and the gradient background do what they say.

mod common;

use glam::Vec3;
use headmotion::face::{Attach, Rig, Shape};
use headmotion::motion::{gaze_quat, Pose};
use headmotion::render::{Background, FrameInput, LightPreset, RenderConfig, Renderer};
use image::RgbaImage;

const SIZE: u32 = 512;

fn config(background: Background) -> RenderConfig {
    RenderConfig {
        width: SIZE,
        height: SIZE,
        background,
        ..Default::default()
    }
}

fn render(r: &mut Renderer, input: &FrameInput) -> RgbaImage {
    let f = r.render_frame(input).unwrap();
    RgbaImage::from_raw(f.width, f.height, f.rgba).unwrap()
}

fn weights(pairs: &[(&str, f32)]) -> [f32; 46] {
    let mut w = [0.0; 46];
    for (n, v) in pairs {
        w[Shape::named(n).unwrap()] = *v;
    }
    w
}

/// Mean sRGB colour of the 3x3 pixels about (x, y).
fn around(img: &RgbaImage, (x, y): (f32, f32)) -> [f32; 3] {
    let mut sum = [0f32; 3];
    for dy in -1..=1 {
        for dx in -1..=1 {
            let p = img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32);
            for (s, v) in sum.iter_mut().zip(p.0) {
                *s += v as f32 / 9.0;
            }
        }
    }
    sum
}

/// A rough luminance of the sRGB pixel at (x, y), 0..255, for comparing
/// neighbouring pixels and frames.
fn luminance(img: &RgbaImage, x: i32, y: i32) -> f32 {
    let p = img.get_pixel(x as u32, y as u32);
    0.3 * p[0] as f32 + 0.6 * p[1] as f32 + 0.1 * p[2] as f32
}

/// Each eye's pupil, in rig space at rest, with the eye's centre: the
/// middle of the eyeball's darkest vertices on its front half.
fn pupils(rig: &Rig) -> Vec<(Vec3, Vec3)> {
    rig.parts
        .iter()
        .filter_map(|p| match p.attach {
            Attach::Eye { centre } => {
                let dark: Vec<Vec3> = p
                    .positions
                    .iter()
                    .zip(&p.colors)
                    .filter(|(v, c)| v.z > centre.z && c[0] as u32 + c[1] as u32 + c[2] as u32 <= 6)
                    .map(|(v, _)| *v)
                    .collect();
                assert!(dark.len() > 5, "{}: no pupil found", p.name);
                Some((dark.iter().sum::<Vec3>() / dark.len() as f32, centre))
            }
            _ => None,
        })
        .collect()
}

/// The lining of each eyeball, seen through the pupil's opening (the
/// triangles that face into the ball), is dark all round: it once took the
/// outside's colours by angle and showed pink once the eye turned.
#[test]
fn the_inside_of_the_eyeballs_is_dark() {
    let rig = common::bundled_rig();
    for part in &rig.parts {
        let Attach::Eye { centre } = part.attach else {
            continue;
        };
        let mut lining = 0;
        for t in part.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| part.positions[t[k] as usize]);
            let normal = (b - a).cross(c - a).normalize_or_zero();
            let out = ((a + b + c) / 3.0 - centre).normalize_or_zero();
            if normal.dot(out) < -0.5 {
                lining += 1;
                for &v in t {
                    let c = part.colors[v as usize];
                    assert!(
                        c[..3].iter().all(|&x| x <= 2),
                        "{}: lining vertex {v} is coloured {c:?}",
                        part.name
                    );
                }
            }
        }
        assert!(lining > 100, "{}: {lining} lining triangles", part.name);
    }
}

/// Where the eye turns (the cases: head 20° yaw, gaze 15° to either
/// side and up, frame 50 of the sample at 24 fps), the pupil is dark at
/// its centre; it once showed the skin behind the eye there.
#[test]
fn pupils_stay_dark_as_the_eyes_turn() {
    let rig = common::bundled_rig();
    let eyes = pupils(&rig);
    assert_eq!(eyes.len(), 2);
    // Close enough that a pupil is some 10 pixels across.
    let mut rig = rig;
    rig.camera = rig.framed_camera(headmotion::face::Framing::Face, 1.0, 24f32.to_radians());
    let Some(mut r) = common::renderer(rig, config(Background::Solid([40, 44, 52]))) else {
        return;
    };
    let sample = headmotion::render::bench::moving_frame(50.0 / 24.0);
    let cases = [
        (Pose::new(0.0, 0.0, 0.0), (0.0, 0.0)),
        (Pose::new(0.0, 20.0, 0.0), (0.0, 0.0)),
        (Pose::new(0.0, 0.0, 0.0), (15.0, 0.0)),
        (Pose::new(0.0, 0.0, 0.0), (-15.0, 0.0)),
        (Pose::new(0.0, -12.0, 0.0), (0.0, 12.0)),
        (sample.pose, sample.gaze),
    ];
    for (pose, gaze) in cases {
        let input = FrameInput {
            pose,
            gaze,
            ..Default::default()
        };
        let img = render(&mut r, &input);
        for &(pupil, centre) in &eyes {
            let turned = centre + gaze_quat(gaze.0, gaze.1) * (pupil - centre);
            let at = r.project(turned, pose);
            // Dark, or the white of the catch light: never the skin's
            // warm hue.
            let [red, green, blue] = around(&img, at);
            assert!(
                red - blue < 20.0 && red - green < 15.0,
                "pose {pose:?}, gaze {gaze:?}: pupil at {at:?} is {:?}",
                [red, green, blue]
            );
        }
    }
}

/// With the mouth wide open the mouth darkens with depth: the back of the
/// mouth is darker than the tongue's tip and the front teeth.
#[test]
fn the_mouth_darkens_with_depth() {
    let rig = common::bundled_rig();
    let mouth = rig
        .parts
        .iter()
        .find(|p| p.name == "Mouth")
        .expect("the bundled head has a mouth")
        .clone();
    let Some(mut r) = common::renderer(rig, config(Background::Solid([40, 44, 52]))) else {
        return;
    };
    let input = FrameInput {
        weights: weights(&[("AU27_MouthStretch", 1.0), ("AU25_LipsPart", 1.0)]),
        ..Default::default()
    };
    let img = render(&mut r, &input);
    let luminance = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    // The mouth's vertices seen in the frame, front (largest z) and back.
    let mut seen: Vec<(f32, f32)> = Vec::new();
    let front = mouth.positions.iter().map(|p| p.z).fold(f32::MIN, f32::max);
    let depth_of = |p: &Vec3| front - p.z;
    let mut by_depth: Vec<&Vec3> = mouth
        .positions
        .iter()
        .filter(|p| p.x.abs() < 0.006)
        .collect();
    by_depth.sort_by(|a, b| depth_of(a).total_cmp(&depth_of(b)));
    for p in [
        by_depth[by_depth.len() / 20],
        by_depth[by_depth.len() * 3 / 5],
    ] {
        let at = r.project(*p, input.pose);
        seen.push((depth_of(p), luminance(around(&img, at))));
    }
    assert!(
        seen[1].1 < 0.8 * seen[0].1,
        "deeper in the mouth (depth, luminance): {seen:?}"
    );
}

/// The pixels where the mouth (`Some(false)`) and the teeth (`Some(true)`)
/// show at `input`: the frame drawn again with the mouth pure green and
/// the teeth pure blue (neither follows the lips' gap then), which no other
/// surface of the head comes near.
fn mouth_pixels(rig: &Rig, cfg: &RenderConfig, input: &FrameInput) -> Vec<Option<bool>> {
    let Some(mut r) = common::renderer(common::mouth_marked(rig.clone()), cfg.clone()) else {
        return Vec::new();
    };
    render(&mut r, input)
        .pixels()
        .map(|p| {
            let [red, green, blue, _] = p.0.map(i32::from);
            if green > red + 40 && green > blue + 40 {
                Some(false)
            } else if blue > red + 40 && blue > green + 40 {
                Some(true)
            } else {
                None
            }
        })
        .collect()
}

/// The bundled head framed on the face at 1024², the close-up the mouth
/// tests look at.
fn face_close_up() -> (Rig, RenderConfig) {
    let mut rig = common::bundled_rig();
    rig.camera = rig.framed_camera(headmotion::face::Framing::Face, 1.0, 24f32.to_radians());
    let cfg = RenderConfig {
        width: 1024,
        height: 1024,
        ..config(Background::Solid([40, 44, 52]))
    };
    (rig, cfg)
}

/// Lips parted over closed teeth (`AU25_LipsPart=1`), the face at rest.
fn lips_parted() -> FrameInput {
    FrameInput {
        weights: weights(&[("AU25_LipsPart", 1.0)]),
        ..Default::default()
    }
}

/// Relative luminance of an sRGB pixel, 0..255 (of the sRGB values, as the
/// eye reads a picture).
fn luma(p: &image::Rgba<u8>) -> f32 {
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// Issue 22: with the jaw dropped and the lips nearly together (`still
/// --weights jawOpen=0.4`, frontal and at 20° yaw, 1024² face framing) one
/// sees through the slit the tongue and the floor of the mouth behind the
/// incisors, and at the corner the back teeth. Lit as if in the open they
/// read as a pink surface over the incisors and white tooth shards; the
/// light reaches them through the slit only, so they are dark: the mouth's
/// pixels near black on average and hardly any of them bright, the teeth
/// dark but for the incisors' edges (mean luma 149 and 136 at first; 92.7
/// and 76.3 before the depth falloff and the mouth's dimmed rim light).
#[test]
fn the_jaw_drop_shows_a_dark_mouth_through_the_slit() {
    let (rig, cfg) = face_close_up();
    // The limits: the mouth's mean luma and the share of its pixels
    // brighter than BRIGHT; the teeth's mean luma (the incisors' edges in
    // the slit's top row stay lit).
    const MEAN: f32 = 10.0;
    const BRIGHT: f32 = 80.0;
    const SHARE: f32 = 0.01;
    const TEETH_MEAN: f32 = 85.0;
    let (mut dark, mut seen) = (true, Vec::new());
    for yaw in [0.0, 20.0] {
        let input = FrameInput {
            pose: Pose::new(0.0, yaw, 0.0),
            weights: weights(&[("AU26_JawDrop", 0.4)]),
            ..Default::default()
        };
        let which = mouth_pixels(&rig, &cfg, &input);
        if which.is_empty() {
            return;
        }
        let Some(mut r) = common::renderer(rig.clone(), cfg.clone()) else {
            return;
        };
        let img = render(&mut r, &input);
        for teeth in [false, true] {
            let l: Vec<f32> = img
                .pixels()
                .zip(&which)
                .filter(|(_, w)| **w == Some(teeth))
                .map(|(p, _)| luma(p))
                .collect();
            let what = if teeth { "teeth" } else { "mouth" };
            assert!(l.len() > 200, "yaw {yaw}: {} {what} pixels", l.len());
            let mean = l.iter().sum::<f32>() / l.len() as f32;
            let bright = l.iter().filter(|&&v| v > BRIGHT).count() as f32 / l.len() as f32;
            seen.push(format!(
                "yaw {yaw} {what}: {} pixels, mean luma {mean:.1}, {:.1} % over {BRIGHT}",
                l.len(),
                bright * 100.0
            ));
            dark &= if teeth {
                mean < TEETH_MEAN
            } else {
                mean < MEAN && bright < SHARE
            };
        }
    }
    eprintln!("through the slit: {seen:#?}");
    assert!(dark, "through the slit: {seen:#?}");
}

/// The mouth wide open with the lips parted keeps its front teeth light:
/// the upper incisors (the teeth's pixels in the middle third of the
/// mouth's width, upper half) are light ivory, and the side teeth, deeper
/// in, under half as bright (Cycles shows them near black; 0.65 of the
/// front before the depth falloff). The sliver of the upper incisors that
/// shows lies in the upper lip's shadow under the portrait key (seen from
/// the key the lip hides it), so it takes the fill and the ambient light
/// and less of the key: mean luma 121 (172 before the lips' shadow).
#[test]
fn the_wide_open_mouth_keeps_its_front_teeth_bright() {
    let (rig, cfg) = face_close_up();
    let input = FrameInput {
        weights: weights(&[("AU27_MouthStretch", 1.0), ("AU25_LipsPart", 1.0)]),
        ..Default::default()
    };
    let which = mouth_pixels(&rig, &cfg, &input);
    if which.is_empty() {
        return;
    }
    let Some(mut r) = common::renderer(rig, cfg) else {
        return;
    };
    let img = render(&mut r, &input);
    let at = |k: usize| ((k % 1024) as u32, (k / 1024) as u32);
    let inside: Vec<(u32, u32)> = (0..which.len())
        .filter(|&k| which[k].is_some())
        .map(at)
        .collect();
    let (x0, x1) = (
        inside.iter().map(|p| p.0).min().unwrap(),
        inside.iter().map(|p| p.0).max().unwrap(),
    );
    let (y0, y1) = (
        inside.iter().map(|p| p.1).min().unwrap(),
        inside.iter().map(|p| p.1).max().unwrap(),
    );
    let front: Vec<f32> = (0..which.len())
        .filter(|&k| which[k] == Some(true))
        .map(at)
        .filter(|&(x, y)| 3 * x > 2 * x0 + x1 && 3 * x < x0 + 2 * x1 && 2 * y < y0 + y1)
        .map(|(x, y)| luma(img.get_pixel(x, y)))
        .collect();
    assert!(front.len() > 300, "{} front teeth pixels", front.len());
    let mean = front.iter().sum::<f32>() / front.len() as f32;
    // The side teeth (the outer thirds of the mouth's width), deeper in,
    // are in the mouth's shade.
    let side: Vec<f32> = (0..which.len())
        .filter(|&k| which[k] == Some(true))
        .map(at)
        .filter(|&(x, _)| 3 * x < 2 * x0 + x1 || 3 * x > x0 + 2 * x1)
        .map(|(x, y)| luma(img.get_pixel(x, y)))
        .collect();
    assert!(side.len() > 300, "{} side teeth pixels", side.len());
    let side_mean = side.iter().sum::<f32>() / side.len() as f32;
    eprintln!(
        "front teeth: {} pixels, mean luma {mean:.1}; side teeth: {} pixels, mean luma {side_mean:.1}",
        front.len(),
        side.len()
    );
    assert!(mean > 100.0, "the front teeth: mean luma {mean:.1}");
    assert!(
        side_mean < 0.5 * mean,
        "the side teeth: mean luma {side_mean:.1}, the front ones {mean:.1}"
    );
}

/// A pixel and its luma: (x, y, luma).
type Lit = (u32, u32, f32);

/// The teeth's pixels at `input` in the close-up, as (x, y, luma), and the
/// rendered frame's mouth bounds (x0, x1, y0, y1) over the mouth and teeth.
fn teeth_lumas(rig: &Rig, cfg: &RenderConfig, input: &FrameInput) -> Option<(Vec<Lit>, [u32; 4])> {
    let (img, teeth, bounds) = teeth_pixels(rig, cfg, input)?;
    let teeth = teeth
        .into_iter()
        .map(|(x, y)| (x, y, luma(img.get_pixel(x, y))))
        .collect();
    Some((teeth, bounds))
}

/// A frame, the pixels where the teeth show in it, and the bounds of the
/// mouth and teeth together (least and greatest x, then y).
type TeethPixels = (RgbaImage, Vec<(u32, u32)>, [u32; 4]);

/// The frame at `input` and where its teeth show (as [`teeth_lumas`]).
fn teeth_pixels(rig: &Rig, cfg: &RenderConfig, input: &FrameInput) -> Option<TeethPixels> {
    let which = mouth_pixels(rig, cfg, input);
    if which.is_empty() {
        return None;
    }
    let mut r = common::renderer(rig.clone(), cfg.clone())?;
    let img = render(&mut r, input);
    let w = cfg.width as usize;
    let at = |k: usize| ((k % w) as u32, (k / w) as u32);
    let inside: Vec<(u32, u32)> = (0..which.len())
        .filter(|&k| which[k].is_some())
        .map(at)
        .collect();
    let bounds = [
        inside.iter().map(|p| p.0).min()?,
        inside.iter().map(|p| p.0).max()?,
        inside.iter().map(|p| p.1).min()?,
        inside.iter().map(|p| p.1).max()?,
    ];
    let teeth = (0..which.len())
        .filter(|&k| which[k] == Some(true))
        .map(at)
        .collect();
    Some((img, teeth, bounds))
}

/// Issue 22: lips parted over closed teeth (`AU25_LipsPart=1`) leave the
/// top of the front teeth in the upper lip's shadow under the portrait
/// key (high on the left), as Cycles shows them: in the middle third of
/// the mouth's width the top quarter of the teeth's rows (just under the
/// lip) is darker than the middle half (mean luma 117 against 155 with the
/// teeth's translucent edges in the middle half; without the lips' shadow
/// and the edges 174 against 169).
#[test]
fn the_upper_lip_shades_the_top_of_the_front_teeth() {
    let (rig, cfg) = face_close_up();
    let input = lips_parted();
    let Some((teeth, [x0, x1, _, _])) = teeth_lumas(&rig, &cfg, &input) else {
        return;
    };
    let front: Vec<&Lit> = teeth
        .iter()
        .filter(|&&(x, _, _)| 3 * x > 2 * x0 + x1 && 3 * x < x0 + 2 * x1)
        .collect();
    assert!(front.len() > 500, "{} front teeth pixels", front.len());
    let top = front.iter().map(|t| t.1).min().unwrap();
    let bottom = front.iter().map(|t| t.1).max().unwrap();
    let band = |lo: u32, hi: u32| {
        let l: Vec<f32> = front
            .iter()
            .filter(|t| t.1 >= lo && t.1 <= hi)
            .map(|t| t.2)
            .collect();
        l.iter().sum::<f32>() / l.len().max(1) as f32
    };
    let quarter = (bottom - top) / 4;
    let (upper, middle) = (
        band(top, top + quarter),
        band(top + quarter, bottom - quarter),
    );
    eprintln!(
        "front teeth rows {top}..{bottom}: top quarter luma {upper:.1}, middle half {middle:.1}"
    );
    assert!(
        upper < 0.9 * middle,
        "top quarter luma {upper:.1}, middle half {middle:.1}"
    );
}

/// The teeth's biting edges are translucent enamel: lips parted over
/// closed teeth (`AU25_LipsPart=1`) show, in the middle third of the
/// mouth's width, the rows where the upper front teeth end greyer and
/// bluer than the rest of the teeth about them. Per row of the front
/// teeth, the mean of blue less red (sRGB codes): in the middle half of
/// the rows (where the upper teeth end and the lower begin) the bluest row
/// stands over 10 codes above the half's mean (20 with the edges, 6 for
/// teeth of one ivory all over, whose bluest row there is the gap between
/// the rows).
#[test]
fn the_teeth_are_translucent_at_their_edges() {
    let (rig, cfg) = face_close_up();
    let Some((img, teeth, [x0, x1, _, _])) = teeth_pixels(&rig, &cfg, &lips_parted()) else {
        return;
    };
    let front: Vec<(u32, u32)> = teeth
        .into_iter()
        .filter(|&(x, _)| 3 * x > 2 * x0 + x1 && 3 * x < x0 + 2 * x1)
        .collect();
    let top = front.iter().map(|p| p.1).min().unwrap();
    let bottom = front.iter().map(|p| p.1).max().unwrap();
    let blueness: Vec<(u32, f32)> = (top..=bottom)
        .filter_map(|y| {
            let row: Vec<f32> = front
                .iter()
                .filter(|p| p.1 == y)
                .map(|&(x, y)| {
                    let p = img.get_pixel(x, y);
                    p[2] as f32 - p[0] as f32
                })
                .collect();
            (row.len() >= 10).then(|| (y, row.iter().sum::<f32>() / row.len() as f32))
        })
        .collect();
    let quarter = (bottom - top) / 4;
    let middle: Vec<(u32, f32)> = blueness
        .into_iter()
        .filter(|(y, _)| *y >= top + quarter && *y <= bottom - quarter)
        .collect();
    let mean = middle.iter().map(|b| b.1).sum::<f32>() / middle.len() as f32;
    let (bluest_row, bluest) =
        middle
            .iter()
            .copied()
            .fold((0, f32::MIN), |a, b| if b.1 > a.1 { b } else { a });
    eprintln!(
        "front teeth rows {top}..{bottom}: in the middle half, bluest row {bluest_row} (blue less red {bluest:.1}), mean {mean:.1}"
    );
    assert!(
        bluest > mean + 10.0,
        "the teeth's edges are no bluer than the rest: {bluest:.1} against {mean:.1}"
    );
}

/// The presets light the head differently, and each is lit; `dramatic`
/// leaves the side away from its key in shadow (a lighting ratio over 3:1).
#[test]
fn light_presets_differ_and_do_what_they_say() {
    let mut frames = Vec::new();
    for preset in LightPreset::ALL {
        let config = RenderConfig {
            light: preset,
            ..config(Background::Solid([0, 0, 0]))
        };
        let Some(mut r) = common::renderer(common::bundled_rig(), config) else {
            return;
        };
        frames.push((preset, render(&mut r, &FrameInput::default())));
    }
    let mean = |img: &RgbaImage, x0: u32, x1: u32, y0: u32, y1: u32| {
        let mut sum = 0.0;
        for y in y0..y1 {
            for x in x0..x1 {
                sum += img.get_pixel(x, y).0[..3]
                    .iter()
                    .map(|&c| c as f32)
                    .sum::<f32>();
            }
        }
        sum / (3 * (x1 - x0) * (y1 - y0)) as f32
    };
    for (i, (a, ia)) in frames.iter().enumerate() {
        for (b, ib) in &frames[i + 1..] {
            let (score, _) = headmotion::compare::flip_images(ia, ib);
            assert!(score.mean > 0.02, "{a:?} and {b:?} look alike: {score:?}");
        }
    }
    let face = |img: &RgbaImage, left: bool| {
        let (x0, x1) = if left { (200, 240) } else { (272, 312) };
        mean(img, x0, x1, 200, 266)
    };
    // A lighting ratio is one of light, so compared in linear light.
    let linear = |code: f32| (code / 255.0).powf(2.2);
    for (preset, img) in &frames {
        assert!(face(img, true) > 20.0, "{preset:?}: the face is unlit");
        if *preset == LightPreset::Dramatic {
            assert!(
                linear(face(img, true)) > 3.0 * linear(face(img, false)),
                "dramatic: lit side {}, far side {}",
                face(img, true),
                face(img, false)
            );
        }
    }
}

/// `--camera-yaw`: the orbiting camera shows the side of the face toward
/// which it moves (the nose, ahead of the face, shifts the other way on
/// screen) and keeps the head in frame.
#[test]
fn an_orbited_camera_shows_the_side_it_moves_to() {
    let rig = common::bundled_rig();
    let nose = Vec3::new(0.0, 0.003, 0.128);
    let (lo, hi) = rig.framing_box(headmotion::face::Framing::Head);
    let target = (lo + hi) * 0.5;
    let mut at = Vec::new();
    for yaw in [0.0, 45.0] {
        let mut turned = rig.clone();
        turned.camera = rig.camera.orbited(target, yaw, 0.0);
        let Some(mut r) = common::renderer(turned, config(Background::Transparent)) else {
            return;
        };
        let img = render(&mut r, &FrameInput::default());
        let covered = img.pixels().filter(|p| p[3] == 255).count();
        assert!(covered > 20_000, "yaw {yaw}: head out of frame");
        at.push(r.project(nose, Pose::default()).0);
    }
    // The camera to the subject's left (+X) sees the nose point to the
    // image's left of where the frontal camera saw it.
    assert!(at[1] < at[0] - 10.0, "nose x: {at:?}");
}

/// A gradient background runs from its top colour to its bottom one, and
/// the head is drawn over it as over a solid one.
#[test]
fn gradient_background_runs_top_to_bottom() {
    let top = [200, 40, 40];
    let bottom = [20, 40, 200];
    let Some(mut g) = common::renderer(
        common::bundled_rig(),
        config(Background::Gradient { top, bottom }),
    ) else {
        return;
    };
    let mut s = Renderer::new(common::bundled_rig(), config(Background::Solid(top))).unwrap();
    let a = render(&mut g, &FrameInput::default());
    let b = render(&mut s, &FrameInput::default());
    assert_eq!(&a.get_pixel(0, 0).0[..3], &top);
    assert_eq!(&a.get_pixel(0, SIZE - 1).0[..3], &bottom);
    assert!(a.pixels().all(|p| p[3] == 255));
    // The middle of the face is the same on both.
    let c = SIZE / 2;
    assert_eq!(a.get_pixel(c, c), b.get_pixel(c, c));
}

/// The bundled head carries the masks its detail shading reads: hair over
/// the crown, brows above the eyes, a wet line on the lower lids only,
/// gloss highest on the lips; each lash a share of its length from its
/// root.
#[test]
fn the_bundled_head_marks_hair_brows_lids_and_lashes() {
    let rig = common::bundled_rig();
    let part = |name: &str| rig.parts.iter().find(|p| p.name == name).unwrap();
    let skin = part("Skin");
    let look = skin.look.as_ref().expect("the skin has look masks");
    assert_eq!(look.masks.len(), skin.positions.len());
    assert_eq!(look.base.len(), skin.positions.len());
    let eye_y = rig
        .parts
        .iter()
        .find_map(|p| match p.attach {
            Attach::Eye { centre } => Some(centre.y),
            _ => None,
        })
        .unwrap();
    let with = |channel: usize, above: u8| {
        skin.positions
            .iter()
            .zip(&look.masks)
            .filter(move |(_, m)| m[channel] > above)
            .map(|(p, _)| *p)
    };
    let hair: Vec<Vec3> = with(0, 200).collect();
    assert!(hair.len() > 300, "{} hair vertices", hair.len());
    // Over the face the hair starts above the brows (at the back it runs
    // down to the nape).
    assert!(
        hair.iter()
            .filter(|p| p.z > 0.06)
            .all(|p| p.y > eye_y + 0.04),
        "hair on the forehead"
    );
    let brows: Vec<Vec3> = with(1, 128).collect();
    assert!(brows.len() > 20, "{} brow vertices", brows.len());
    assert!(brows
        .iter()
        .all(|p| p.y > eye_y && p.y < eye_y + 0.04 && p.z > 0.07));
    let wet: Vec<Vec3> = with(3, 128).collect();
    assert!(!wet.is_empty(), "no wet line");
    assert!(wet.iter().all(|p| p.y < eye_y), "a wet line above the eyes");
    // Under the painted hair lies skin: brighter than the paint.
    let (painted, beneath) = skin
        .colors
        .iter()
        .zip(&look.base)
        .zip(&look.masks)
        .filter(|(_, m)| m[0] == 255)
        .fold((0u64, 0u64), |(a, b), ((c, s), _)| {
            (a + c[0] as u64, b + s[0] as u64)
        });
    assert!(
        beneath > 3 * painted,
        "scalp {beneath} against hair {painted}"
    );
    let gloss = |p: &[u8; 4]| p[2];
    let lips = look.masks.iter().map(gloss).max().unwrap();
    assert!(lips > 230, "glossiest {lips}");
    let lashes = part("Lashes")
        .look
        .as_ref()
        .expect("the lashes have look masks");
    let along: Vec<u8> = lashes.masks.iter().map(|m| m[0]).collect();
    assert!(along.iter().any(|&a| a < 20) && along.iter().any(|&a| a > 235));
}

/// Hair is drawn with a texture (the crown varies from pixel to pixel, a
/// painted cap or the bald scalp do not) and `hair: false` (`--hair none`) leaves a bald
/// scalp, brighter, while the face below is untouched.
#[test]
fn hair_is_strands_and_none_is_bald() {
    let rig = common::bundled_rig();
    let mut framed = rig.clone();
    framed.camera = rig.framed_camera(headmotion::face::Framing::Head, 1.0, 24f32.to_radians());
    let Some(mut with_hair) =
        common::renderer(framed.clone(), config(Background::Solid([0, 0, 0])))
    else {
        return;
    };
    let bald_config = RenderConfig {
        hair: false,
        ..config(Background::Solid([0, 0, 0]))
    };
    let mut bald = Renderer::new(framed, bald_config).unwrap();
    let a = render(&mut with_hair, &FrameInput::default());
    let b = render(&mut bald, &FrameInput::default());
    let crown = with_hair.project(Vec3::new(0.0, 0.135, 0.03), Pose::default());
    let (cx, cy) = (crown.0 as i32, crown.1 as i32);
    let mut hair_sum = 0.0;
    let mut bald_sum = 0.0;
    let mut steps = 0.0;
    let mut bald_steps = 0.0;
    let mut n = 0.0;
    for y in cy - 8..=cy + 8 {
        for x in cx - 8..=cx + 8 {
            hair_sum += luminance(&a, x, y);
            bald_sum += luminance(&b, x, y);
            steps += (luminance(&a, x + 1, y) - luminance(&a, x, y)).abs();
            bald_steps += (luminance(&b, x + 1, y) - luminance(&b, x, y)).abs();
            n += 1.0;
        }
    }
    let (hair, scalp, step, bald_step) = (hair_sum / n, bald_sum / n, steps / n, bald_steps / n);
    eprintln!("crown: hair {hair:.1}, scalp {scalp:.1}; neighbouring pixels differ by {step:.2} (bald {bald_step:.2})");
    assert!(
        scalp > 2.0 * hair,
        "scalp {scalp:.1} against hair {hair:.1}"
    );
    // At 512² the hair is drawn in clumps (see hair_and_brows_move_without_boiling):
    // a texture, over the smooth skin's variation.
    assert!(
        step > 1.0 && step > 10.0 * bald_step,
        "neighbouring hair pixels differ by {step:.2} on average (bald scalp {bald_step:.2})"
    );
    // The face, from the chin up past the eyes, is the same without hair.
    let chin = with_hair.project(Vec3::new(0.0, -0.06, 0.1), Pose::default());
    let eyes = with_hair.project(Vec3::new(0.0, 0.036, 0.1), Pose::default());
    for y in eyes.1 as u32..chin.1 as u32 {
        assert_eq!(
            a.get_pixel(SIZE / 2, y),
            b.get_pixel(SIZE / 2, y),
            "row {y}"
        );
    }
}

/// The detail shading drawn in groups of triangles, each computing only
/// what its triangles carry, gives the same pixels as one draw computing
/// everything (at close framing, where the level keeps every feature), and
/// the level follows the size of a pixel on the head: the default 512²
/// framing and 1080p have no pores, no single strands and no shells (the
/// hair and brows in clumps, wider at 512²), the 1024² face framing
/// everything.
#[test]
fn the_detail_in_groups_matches_the_full_shading() {
    use headmotion::render::{Detail, DetailLevel};
    let rig = common::bundled_rig();
    let mut face = rig.clone();
    face.camera = rig.framed_camera(headmotion::face::Framing::Face, 1.0, 24f32.to_radians());
    let close = |detail| RenderConfig {
        width: 1024,
        height: 1024,
        detail,
        ..config(Background::Solid([40, 44, 52]))
    };
    let Some(mut grouped) = common::renderer(face.clone(), close(Detail::Auto)) else {
        return;
    };
    let mut full = Renderer::new(face, close(Detail::Full)).unwrap();
    assert_eq!(
        grouped.detail_level(),
        DetailLevel {
            grouped: true,
            ..DetailLevel::FULL
        }
    );
    let mut smile = FrameInput {
        pose: Pose::new(4.0, 15.0, -3.0),
        ..Default::default()
    };
    smile.weights = weights(&[
        ("AU12_LipCornerPuller_L", 1.0),
        ("AU12_LipCornerPuller_R", 1.0),
        ("AU1_InnerBrowRaiser_L", 0.6),
        ("AU1_InnerBrowRaiser_R", 0.6),
    ]);
    for input in [FrameInput::default(), smile] {
        let a = render(&mut grouped, &input);
        let b = render(&mut full, &input);
        assert!(a == b, "grouped and full detail differ at {:?}", input.pose);
    }
    let level = |width, height| {
        let config = RenderConfig {
            width,
            height,
            ..Default::default()
        };
        Renderer::new(rig.clone(), config).unwrap().detail_level()
    };
    let default = level(512, 512);
    assert!(!default.pores && !default.strands && default.shell_layers == 0);
    assert!(default.clump > 3.0, "{default:?}");
    let hd = level(1920, 1080);
    assert!(!hd.pores && !hd.strands && hd.shell_layers == 0);
    assert!(hd.clump > 1.5 && hd.clump < default.clump, "{hd:?}");
}

/// The hair, its hairline and the brows move with the head, without
/// boiling, as it turns slowly (0.15° a frame, the sample's pace at 120
/// fps) at the default 512² and at 1080p: over three frames a pixel's
/// change is steady (the second difference under the first, as a pattern
/// fixed on the skin gives), not the noise of strands finer than a pixel
/// sampled once each (a mean change of 16 and 14 sRGB codes a frame at the
/// crown and brows, which the second difference exceeds). The crown keeps a
/// texture: neighbouring pixels differ.
#[test]
fn hair_and_brows_move_without_boiling() {
    let rig = common::bundled_rig();
    for (width, height) in [(512, 512), (1920, 1080)] {
        let cfg = RenderConfig {
            width,
            height,
            ..config(Background::Solid([40, 44, 52]))
        };
        let Some(mut r) = common::renderer(rig.clone(), cfg) else {
            return;
        };
        let pose = |yaw| Pose::new(-4.0, yaw, 2.0);
        let frames: Vec<RgbaImage> = [10.0, 10.15, 10.3]
            .into_iter()
            .map(|yaw| {
                render(
                    &mut r,
                    &FrameInput {
                        pose: pose(yaw),
                        ..Default::default()
                    },
                )
            })
            .collect();
        // Over a patch about a point of the head (half-size `h` pixels):
        // the mean change from the first frame to the second, the mean
        // second difference of the three, and the mean step between
        // neighbouring pixels of the first.
        let patch = |point: Vec3, h: i32| {
            let (cx, cy) = r.project(point, pose(10.0));
            let (cx, cy) = (cx as i32, cy as i32);
            let (mut change, mut jitter, mut step, mut n) = (0.0, 0.0, 0.0, 0.0);
            for y in cy - h..=cy + h {
                for x in cx - h..=cx + h {
                    let [a, b, c] = [0, 1, 2].map(|k| luminance(&frames[k], x, y));
                    change += (b - a).abs();
                    jitter += (a - 2.0 * b + c).abs();
                    step += (luminance(&frames[0], x + 1, y) - a).abs();
                    n += 1.0;
                }
            }
            (change / n, jitter / n, step / n)
        };
        let s = height as i32 / 512;
        let size = format!("{width}x{height}");
        for (name, point, h) in [
            ("crown", Vec3::new(0.0, 0.135, 0.03), 8 * s),
            ("brow", Vec3::new(0.03, 0.065, 0.1), 3 * s),
            ("hairline", Vec3::new(0.0, 0.104, 0.09), 4 * s),
        ] {
            let (change, jitter, step) = patch(point, h);
            eprintln!(
                "{size} {name}: change {change:.2}, second difference {jitter:.2}, step {step:.2}"
            );
            assert!(
                jitter < 0.8 * change + 0.3,
                "{size}: the {name} boils: second difference {jitter:.2} against a change of {change:.2}"
            );
            assert!(
                change < 6.0,
                "{size}: the {name} changes by {change:.2} a frame"
            );
            if name == "crown" {
                assert!(
                    step > 1.5,
                    "{size}: crown pixels differ by {step:.2} from their neighbours"
                );
            }
        }
    }
}

/// The hairline breaks into tufts where the hair thins toward the forehead
/// (at 512² each clump of it ends at a length of its own), rather than
/// running as one soft painted line: along the band just below the
/// hairline, neighbouring pixels differ as hair and skin alternate (2.7
/// sRGB codes of luminance on average for the smooth line this replaced,
/// 9.3 with the tufts), and the tufts hold still as the head turns.
#[test]
fn the_hairline_breaks_into_tufts() {
    let rig = common::bundled_rig();
    let Some(mut r) = common::renderer(rig, config(Background::Solid([40, 44, 52]))) else {
        return;
    };
    let img = render(&mut r, &FrameInput::default());
    let crown = r.project(Vec3::new(0.0, 0.135, 0.03), Pose::default());
    let brow = r.project(Vec3::new(0.03, 0.065, 0.1), Pose::default());
    let (hair_row, skin_row) = (crown.1 as i32, brow.1 as i32 - 15);
    let centre = crown.0 as i32;
    // Per column across the forehead, the first row up from the skin that
    // is darker than halfway between the skin and the hair above it.
    let columns: Vec<i32> = (centre - 65..centre + 70).collect();
    let edges: Vec<i32> = columns
        .iter()
        .map(|&x| {
            let mid = 0.5 * (luminance(&img, x, skin_row) + luminance(&img, x, hair_row));
            let mut y = skin_row;
            while y > hair_row && luminance(&img, x, y) > mid {
                y -= 1;
            }
            y
        })
        .collect();
    assert!(
        edges.iter().all(|&y| y > hair_row && y < skin_row),
        "no hairline between rows {hair_row} and {skin_row}: {edges:?}"
    );
    // The line's course: the edge's mean over 31 columns about each.
    let course: Vec<i32> = (0..edges.len())
        .map(|i| {
            let span = &edges[i.saturating_sub(15)..(i + 16).min(edges.len())];
            (span.iter().sum::<i32>() as f32 / span.len() as f32).round() as i32
        })
        .collect();
    let steps: Vec<f32> = columns
        .windows(2)
        .zip(&course)
        .map(|(x, &y)| (luminance(&img, x[1], y + 2) - luminance(&img, x[0], y + 2)).abs())
        .collect();
    let step = steps.iter().sum::<f32>() / steps.len() as f32;
    eprintln!(
        "hairline: rows {}..{}, neighbouring pixels 2 px below it differ by {step:.2}",
        edges.iter().min().unwrap(),
        edges.iter().max().unwrap()
    );
    assert!(
        step > 6.0,
        "the hairline is one smooth line: neighbouring pixels below it differ by {step:.2}"
    );
}

/// The lips' fine lines at the 1024² face framing, where they are drawn:
/// furrows of their own depths and lengths, not a regular weave. Across
/// the lower lip, each row's fine detail (its luminance less a 9-pixel
/// mean) matches itself shifted by a few pixels no better than a texture
/// without a period does: the median over the rows of the best
/// correlation at a shift of 4 to 29 pixels was 0.65 for the wave this
/// replaced (which read as fabric) and is 0.40 now. The lines are
/// still there: the detail keeps a spread of over a code.
#[test]
fn the_lip_lines_are_not_a_weave() {
    let (rig, cfg) = face_close_up();
    let Some(mut r) = common::renderer(rig, cfg) else {
        return;
    };
    let img = render(&mut r, &FrameInput::default());
    let at = |x: f32, y: f32| r.project(Vec3::new(x, y, 0.115), Pose::default());
    let (top, bottom) = (at(0.0, -0.0355).1 as i32, at(0.0, -0.040).1 as i32);
    let (left, right) = (at(-0.009, -0.038).0 as i32, at(0.009, -0.038).0 as i32);
    assert!(
        bottom - top > 20 && right - left > 100,
        "lower lip rows {top}..{bottom}, columns {left}..{right}"
    );
    let mut best = Vec::new();
    let mut spread = 0.0;
    for y in (top..bottom).step_by(4) {
        let row: Vec<f32> = (left..right).map(|x| luminance(&img, x, y)).collect();
        let detail: Vec<f32> = (4..row.len() - 4)
            .map(|i| row[i] - row[i - 4..=i + 4].iter().sum::<f32>() / 9.0)
            .collect();
        let mean = detail.iter().sum::<f32>() / detail.len() as f32;
        let d: Vec<f32> = detail.iter().map(|v| v - mean).collect();
        let energy: f32 = d.iter().map(|v| v * v).sum();
        spread += (energy / d.len() as f32).sqrt();
        let correlation =
            |k: usize| d.iter().zip(&d[k..]).map(|(a, b)| a * b).sum::<f32>() / energy;
        best.push((4..30).map(correlation).fold(f32::MIN, f32::max));
    }
    spread /= best.len() as f32;
    best.sort_by(f32::total_cmp);
    let median = best[best.len() / 2];
    eprintln!(
        "lower lip: {} rows, median best correlation {median:.2}, detail spread {spread:.2}",
        best.len()
    );
    assert!(
        median < 0.5,
        "the lip lines repeat: median best correlation {median:.2} ({best:?})"
    );
    assert!(
        spread > 1.0,
        "the lips have no fine lines: detail spread {spread:.2}"
    );
}

/// `--background FILE`: an image covers the frame (scaled by its shorter
/// side, cropped about its centre), the head is drawn over it as over a
/// solid colour, and the same file gives the same frame.
#[test]
fn an_image_background_covers_the_frame() {
    // 1024×512, left half red, right half blue, an sRGB PNG on disk, read
    // as `--background` reads it: a square frame shows the middle half of
    // it, the edge between the colours at the frame's middle column.
    let dir = common::scratch("look2-background");
    let path = dir.join("halves.png");
    let halves = RgbaImage::from_fn(1024, 512, |x, _| {
        if x < 512 {
            image::Rgba([200, 30, 30, 255])
        } else {
            image::Rgba([30, 30, 200, 255])
        }
    });
    halves.save(&path).unwrap();
    let bg = headmotion::render::BackgroundImage::open(&path).unwrap();
    let Some(mut r) =
        common::renderer(common::bundled_rig(), config(Background::Image(bg.clone())))
    else {
        return;
    };
    let mut s = Renderer::new(
        common::bundled_rig(),
        config(Background::Solid([200, 30, 30])),
    )
    .unwrap();
    let a = render(&mut r, &FrameInput::default());
    let b = render(&mut s, &FrameInput::default());
    assert!(a.pixels().all(|p| p[3] == 255));
    // The corners: red on the left, blue on the right, exactly the file's
    // colours (sRGB in, sRGB out).
    assert_eq!(&a.get_pixel(0, 0).0[..3], &[200, 30, 30]);
    assert_eq!(&a.get_pixel(0, SIZE - 1).0[..3], &[200, 30, 30]);
    assert_eq!(&a.get_pixel(SIZE - 1, 0).0[..3], &[30, 30, 200]);
    assert_eq!(&a.get_pixel(SIZE - 1, SIZE - 1).0[..3], &[30, 30, 200]);
    // The edge lies at the middle (the crop is centred), a pixel wide.
    assert_eq!(&a.get_pixel(SIZE / 2 - 2, 0).0[..3], &[200, 30, 30]);
    assert_eq!(&a.get_pixel(SIZE / 2 + 1, 0).0[..3], &[30, 30, 200]);
    // The head is the same over the image as over a solid colour.
    let c = SIZE / 2;
    assert_eq!(a.get_pixel(c, c), b.get_pixel(c, c));
    // Deterministic: a second renderer from the file gives the same bytes.
    let again = headmotion::render::BackgroundImage::open(&path).unwrap();
    let mut r2 = Renderer::new(common::bundled_rig(), config(Background::Image(again))).unwrap();
    assert_eq!(render(&mut r2, &FrameInput::default()), a);
}

/// A background file that is missing or not an image is one line naming
/// it, exit 2, and no frame written.
#[test]
fn a_bad_background_file_is_one_line_and_exit_2() {
    let dir = common::scratch("look2-background-bad");
    let junk = dir.join("junk.jpg");
    std::fs::write(&junk, b"this is no jpeg").unwrap();
    let out_png = dir.join("out.png");
    for bg in [junk.clone(), dir.join("missing.png")] {
        let out = common::run(&[
            "still",
            "-o",
            out_png.to_str().unwrap(),
            "--background",
            bg.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(bg.to_str().unwrap()), "{err}");
        assert!(!out_png.exists());
    }
}

/// The renderer's memory stays flat over a moving take: `bench` (head
/// turning, jaw, blinks, gaze) reports the peak RSS after a quarter of its
/// frames and after all of them. When the per-part block was a uniform
/// buffer rewritten every frame, lavapipe compiled and kept a new variant
/// of the pipelines every frame: 215 MiB after 30 frames, 386 MiB after
/// 120 at 512x512.
#[test]
fn memory_stays_flat_while_the_head_moves() {
    let out = std::process::Command::new(common::bin())
        .args(["bench", "--configs", "512", "--frames", "120"])
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .find(|l| l.contains("peak RSS"))
        .unwrap_or_else(|| panic!("no peak RSS in bench's output:\n{text}"));
    let tail = &line[line.find("peak RSS").unwrap() + "peak RSS".len()..];
    let mib: Vec<f64> = tail
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    // "A MiB after 30 frames, B MiB after 120"
    let (early, late) = (mib[0], mib[2]);
    println!("peak RSS {early} MiB after 30 frames, {late} MiB after 120");
    assert!(
        late - early < 20.0,
        "memory grew from {early} to {late} MiB over 90 frames: {line}"
    );
}
