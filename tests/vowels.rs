//! Vowels that read apart in the render: the phone mouth driver's targets
//! for AA (open), IY (spread) and UW (rounded), and the AA of "Mom" between
//! two closures, rendered on the bundled head and measured in the pixels
//! of the mouth opening (its height and width), not in the weights.
//!
//! `VOWEL_STILLS=DIR` also writes the stills there to look at.

mod common;

use headmotion::face::mouth::phones::mouth;
use headmotion::face::{Framing, Shape};
use headmotion::phones::{Phone, PhoneSegment};
use headmotion::prosody::Prosody;
use headmotion::render::{Background, FrameInput, RenderConfig};
use image::RgbaImage;

const SIZE: u32 = 320;
/// Mouth-driver frames per second.
const RATE: f64 = 120.0;

/// The weights at `at` seconds of `phones`, at the loudness of a stressed
/// vowel (a steady level: 1 on the driver's scale).
fn weights_at(phones: &[PhoneSegment], at: f64) -> [f32; 46] {
    let end = phones.last().map_or(1.0, |p| p.end);
    let n = (end * RATE) as usize;
    let prosody = Prosody {
        frame_rate: RATE,
        f0_hz: vec![120.0; n],
        energy_db: vec![-20.0; n],
        ..Default::default()
    };
    let frames = mouth(&prosody, phones, 1.0);
    let mut w = [0.0; 46];
    for (shape, v) in &frames[(at * RATE).round() as usize] {
        w[*shape] = *v;
    }
    w
}

/// A vowel held 0.25 s between silences, at its midpoint.
fn vowel(phone: Phone) -> [f32; 46] {
    let phones = [
        PhoneSegment::new(Phone::Sil, 0.0, 0.3),
        PhoneSegment::new(phone, 0.3, 0.55),
        PhoneSegment::new(Phone::Sil, 0.55, 0.9),
    ];
    weights_at(&phones, 0.425)
}

/// Whether a pixel shows the inside of the mouth: the frames are drawn
/// with the mouth pure green and the teeth pure blue (see [`marked`]), so
/// the opening is measured whatever light the inside of the mouth holds
/// (it once was the dark behind the teeth or the teeth's pale ivory, which
/// moved with the mouth's shading).
fn inside(p: &image::Rgba<u8>) -> bool {
    let [r, g, b, a] = p.0.map(i32::from);
    a == 255 && ((g > r + 40 && g > b + 40) || (b > r + 40 && b > g + 40))
}

/// The opening of the mouth: pixels of the inside in the lower half of the
/// face that are not inside in the neutral face, as (rows holding two or more, the widest such row's
/// extent in pixels, their count).
fn opening(img: &RgbaImage, neutral: &RgbaImage) -> (u32, u32, usize) {
    let (mut rows, mut widest, mut count) = (0, 0, 0);
    for y in SIZE / 2..SIZE {
        let xs: Vec<u32> = (SIZE / 4..3 * SIZE / 4)
            .filter(|&x| inside(img.get_pixel(x, y)) && !inside(neutral.get_pixel(x, y)))
            .collect();
        count += xs.len();
        // Single pixels are specks of shading on the lips.
        if xs.len() >= 2 {
            rows += 1;
            widest = widest.max(xs[xs.len() - 1] - xs[0] + 1);
        }
    }
    (rows, widest, count)
}

#[test]
fn vowel_targets_read_apart_in_the_pixels() {
    let mut rig = common::bundled_rig();
    rig.camera = rig.framed_camera(Framing::Face, 1.0, rig.camera.yfov);
    let config = RenderConfig {
        width: SIZE,
        height: SIZE,
        background: Background::Transparent,
        ..Default::default()
    };
    let Some(mut r) = common::renderer(common::mouth_marked(rig), config) else {
        return;
    };
    let save = std::env::var_os("VOWEL_STILLS").map(std::path::PathBuf::from);
    let mut draw = |name: &str, weights: [f32; 46]| {
        let f = r
            .render_frame(&FrameInput {
                weights,
                ..Default::default()
            })
            .unwrap();
        let img = RgbaImage::from_raw(f.width, f.height, f.rgba).unwrap();
        if let Some(dir) = &save {
            std::fs::create_dir_all(dir).unwrap();
            img.save(dir.join(format!("{name}.png"))).unwrap();
        }
        img
    };
    let neutral = draw("neutral", [0.0; 46]);
    let mut render = |name: &str, weights: [f32; 46]| {
        let o = opening(&draw(name, weights), &neutral);
        let pick = |s: Shape| weights[s];
        eprintln!(
            "{name}: opening {} rows, {} px wide, {} px; jaw {:.2} part {:.2} stretch {:.2} pucker {:.2} funnel {:.2} corners {:.2}",
            o.0,
            o.1,
            o.2,
            pick(Shape::JawDrop),
            pick(Shape::LipsPart),
            pick(Shape::LipStretcherL),
            pick(Shape::LipPucker),
            pick(Shape::LipFunneler),
            pick(Shape::LipCornerPullerL)
        );
        o
    };
    let aa = render("AA", vowel(Phone::Aa));
    let iy = render("IY", vowel(Phone::Iy));
    let uw = render("UW", vowel(Phone::Uw));
    let eh = render("EH", vowel(Phone::Eh));
    let ah = render("AH", vowel(Phone::Ah));
    // "Mom": 70 ms closures around a 150 ms vowel, at the vowel's middle.
    let mom = [
        PhoneSegment::new(Phone::Sil, 0.0, 0.3),
        PhoneSegment::new(Phone::M, 0.3, 0.37),
        PhoneSegment::new(Phone::Aa, 0.37, 0.52),
        PhoneSegment::new(Phone::M, 0.52, 0.59),
        PhoneSegment::new(Phone::Sil, 0.59, 0.9),
    ];
    let mom = render("Mom", weights_at(&mom, 0.445));
    // AA opens tallest; IY is a wide slit; UW a small round opening.
    assert!(
        aa.0 as f32 >= 1.6 * iy.0 as f32 && aa.0 >= iy.0 + 6,
        "AA {aa:?} vs IY {iy:?}: opening height"
    );
    assert!(
        iy.1 as f32 >= 1.3 * uw.1 as f32,
        "IY {iy:?} vs UW {uw:?}: opening width"
    );
    assert!(
        aa.0 as f32 >= 1.3 * ah.0 as f32 && ah.0 as f32 >= 1.2 * iy.0 as f32,
        "heights: AA {aa:?}, AH {ah:?}, IY {iy:?}"
    );
    assert!(
        eh.0 > iy.0 && eh.1 > uw.1,
        "EH {eh:?} between IY {iy:?} and AA, wider than UW {uw:?}"
    );
    // The vowel of "Mom" opens at least two thirds as tall as AA alone.
    assert!(
        mom.0 as f32 >= 0.66 * aa.0 as f32,
        "Mom {mom:?} vs AA {aa:?}"
    );
}
