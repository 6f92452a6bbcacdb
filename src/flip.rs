//! NVIDIA FLIP for 8-bit sRGB images (the LDR metric of Andersson et al.,
//! "FLIP: A Difference Evaluator for Alternating Images", HPG 2020), at
//! FLIP's default 67 pixels per degree.
//!
//! The arithmetic is the reference CPU implementation's (FLIP 1.2 as built
//! by the `nv-flip-sys` crate): single precision throughout, the same
//! constants, the same separable filters with clamped borders, and every
//! sum taken in the same order, so the error map equals the reference's bit
//! for bit on the same libm (a test checks it against `nv_flip`). What
//! differs is how the work is laid out:
//! - the sRGB to linear transfer is a table over the 256 byte values;
//! - each filter runs over one channel at a time with the loop over taps
//!   outside the loop over pixels, so the pixel loop vectorises (the order
//!   in which each pixel's taps are summed is unchanged);
//! - the large intermediate buffers are kept per thread between calls;
//! - bands of rows can be filtered on several threads;
//! - a pixel whose filtered colours are equal in both images skips the
//!   CIELab conversion: its colour error is exactly 0 either way, as is
//!   its feature difference when its filtered features are equal.

use std::cell::RefCell;
use std::hint::black_box;
use std::sync::OnceLock;

/// FLIP's default observer: 0.7 m from a 0.7 m wide 4K monitor, in pixels
/// per degree of visual angle (the reference's `DEFAULT_PIXELS_PER_DEGREE`).
pub const PIXELS_PER_DEGREE: f32 = 67.0;

/// The reference's pi (3.14159265358979f), the same single-precision value.
const PI: f32 = std::f32::consts::PI;

/// FLIP's colour-pipeline exponent q_c, the error cut-off p_c and the
/// share of [0, 1] below it p_t (the paper's Section 4).
const GQC: f32 = 0.7;
const GPC: f32 = 0.4;
const GPT: f32 = 0.95;
/// Feature-detector width w (degrees) and feature exponent q_f.
const GW: f32 = 0.082;
const GQF: f32 = 0.5;

/// D65 white in XYZ, and its inverse, as the reference writes them (its
/// literals digit for digit, so they round to the same floats).
#[allow(clippy::excessive_precision)]
const WHITE: [f32; 3] = [0.950428545, 1.000000000, 1.088900371];
#[allow(clippy::excessive_precision)]
const INV_WHITE: [f32; 3] = [1.052156925, 1.000000000, 0.918357670];

/// Linear sRGB to XYZ (D65), written as the reference's exact fractions.
const RGB_TO_XYZ: [[f32; 3]; 3] = [
    [
        10135552.0 / 24577794.0,
        8788810.0 / 24577794.0,
        4435075.0 / 24577794.0,
    ],
    [
        2613072.0 / 12288897.0,
        8788810.0 / 12288897.0,
        887015.0 / 12288897.0,
    ],
    [
        1425312.0 / 73733382.0,
        8788810.0 / 73733382.0,
        70074185.0 / 73733382.0,
    ],
];
/// XYZ (D65) to linear sRGB, the reference's literals.
#[allow(clippy::excessive_precision)]
const XYZ_TO_RGB: [[f32; 3]; 3] = [
    [3.241003275, -1.537398934, -0.498615861],
    [-0.969224334, 1.875930071, 0.041554224],
    [0.055639423, -0.204011202, 1.057148933],
];

fn mat(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    m.map(|r| r[0] * v[0] + r[1] * v[1] + r[2] * v[2])
}

/// The filters and constants for one viewing distance.
struct Setup {
    /// Spatial (contrast sensitivity) filters: achromatic, red-green, and
    /// the blue-yellow channel's two Gaussians, each of width 2 r_c + 1.
    y: Vec<f32>,
    cx: Vec<f32>,
    cz1: Vec<f32>,
    cz2: Vec<f32>,
    /// Feature filters: Gaussian, its first and second derivatives.
    g: Vec<f32>,
    dg: Vec<f32>,
    ddg: Vec<f32>,
    /// sRGB byte to linear value.
    linear: [f32; 256],
    /// The largest colour distance (green to blue) after the exponent.
    cmax: f32,
    pccmax: f32,
    /// Exponents kept opaque so the compiler calls `powf` for them just
    /// as the reference does (it could otherwise turn x^0.5 into a square
    /// root, which rounds differently).
    third: f32,
    gqc: f32,
    gqf: f32,
}

impl Setup {
    fn radius_color(&self) -> usize {
        self.y.len() / 2
    }
    fn radius_feature(&self) -> usize {
        self.g.len() / 2
    }
}

/// Gaussian in the paper's alternative form, a sqrt(pi/b) exp(-pi^2 x^2/b).
fn gaussian_ab(x2: f32, a: f32, b: f32) -> f32 {
    a * (PI / b).sqrt() * (-(PI * PI) * x2 / b).exp()
}

/// The square root of the Gaussian's amplitude, to split the blue-yellow
/// filter's sum of two Gaussians into two separable ones.
fn gaussian_ab_sqrt(x2: f32, a: f32, b: f32) -> f32 {
    (a * (PI / b).sqrt()).sqrt() * (-(PI * PI) * x2 / b).exp()
}

fn setup() -> &'static Setup {
    static SETUP: OnceLock<Setup> = OnceLock::new();
    SETUP.get_or_init(|| build(black_box(PIXELS_PER_DEGREE)))
}

fn build(ppd: f32) -> Setup {
    // Contrast sensitivity Gaussians (a, b) per channel (the paper's Table 1).
    let (a_y, b_y) = (1.0f32, 0.0047f32);
    let (a_cx, b_cx) = (1.0f32, 0.0053f32);
    let (a_cz1, b_cz1) = (34.1f32, 0.04f32);
    let (a_cz2, b_cz2) = (13.5f32, 0.025f32);
    let widest = b_cz1; // the largest b of all six
    let rc = (3.0 * (widest / (2.0 * (PI * PI))).sqrt() * ppd).ceil() as i32;
    let dx = 1.0 / ppd;
    let mut taps = Vec::new();
    let (mut sy, mut scx, mut sz1, mut sz2) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for k in -rc..=rc {
        let x = k as f32 * dx;
        let x2 = x * x;
        let t = [
            gaussian_ab(x2, a_y, b_y),
            gaussian_ab(x2, a_cx, b_cx),
            gaussian_ab_sqrt(x2, a_cz1, b_cz1),
            gaussian_ab_sqrt(x2, a_cz2, b_cz2),
        ];
        sy += t[0];
        scx += t[1];
        sz1 += t[2];
        sz2 += t[3];
        taps.push(t);
    }
    let (ny, ncx) = (1.0 / sy, 1.0 / scx);
    let nz = 1.0 / (sz1 * sz1 + sz2 * sz2).sqrt();

    let sd = 0.5 * GW * ppd;
    let rf = (3.0 * sd).ceil() as i32;
    let mut feat = Vec::new();
    let (mut gs, mut dpos, mut dneg, mut ddpos, mut ddneg) =
        (0.0f32, 0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for k in -rf..=rf {
        let x = k as f32;
        let g = (-(x * x) / (2.0 * sd * sd)).exp();
        gs += g;
        let dg = -x * g;
        if dg > 0.0 {
            dpos += dg;
        } else {
            dneg -= dg;
        }
        let ddg = (x * x / (sd * sd) - 1.0) * g;
        if ddg > 0.0 {
            ddpos += ddg;
        } else {
            ddneg -= ddg;
        }
        feat.push([g, dg, ddg]);
    }

    let mut linear = [0.0f32; 256];
    let gamma = black_box(2.4f32);
    for (v, out) in linear.iter_mut().enumerate() {
        let s = v as f32 / 255.0;
        *out = if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(gamma)
        };
    }

    let third = black_box(1.0f32 / 3.0);
    let gqc = black_box(GQC);
    let lab = |rgb: [f32; 3]| hunt(lab_of_xyz(mat(&RGB_TO_XYZ, rgb), third));
    let cmax = hyab(
        lab(black_box([0.0, 1.0, 0.0])),
        lab(black_box([0.0, 0.0, 1.0])),
    )
    .powf(gqc);
    Setup {
        y: taps.iter().map(|t| t[0] * ny).collect(),
        cx: taps.iter().map(|t| t[1] * ncx).collect(),
        cz1: taps.iter().map(|t| t[2] * nz).collect(),
        cz2: taps.iter().map(|t| t[3] * nz).collect(),
        g: feat.iter().map(|t| t[0] / gs).collect(),
        dg: feat
            .iter()
            .map(|t| t[1] / if t[1] > 0.0 { dpos } else { dneg })
            .collect(),
        ddg: feat
            .iter()
            .map(|t| t[2] / if t[2] > 0.0 { ddpos } else { ddneg })
            .collect(),
        linear,
        cmax,
        pccmax: GPC * cmax,
        third,
        gqc,
        gqf: black_box(GQF),
    }
}

/// XYZ to CIELab (D65 white).
fn lab_of_xyz(xyz: [f32; 3], third: f32) -> [f32; 3] {
    let delta = 6.0f32 / 29.0;
    let delta2 = delta * delta;
    let delta3 = delta * delta2;
    let factor = 1.0 / (3.0 * delta2);
    let term = 4.0f32 / 29.0;
    let f = |i: usize| {
        let t = xyz[i] * INV_WHITE[i];
        if t > delta3 {
            t.powf(third)
        } else {
            factor * t + term
        }
    };
    let (fx, fy, fz) = (f(0), f(1), f(2));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The Hunt adjustment: chroma scaled by lightness.
fn hunt(lab: [f32; 3]) -> [f32; 3] {
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

/// HyAB distance: city-block in lightness, Euclidean in chroma.
fn hyab(a: [f32; 3], b: [f32; 3]) -> f32 {
    let (da, db) = (a[1] - b[1], a[2] - b[2]);
    (a[0] - b[0]).abs() + (da * da + db * db).sqrt()
}

/// A filtered YCxCz colour to Hunt-adjusted CIELab, through linear RGB
/// clamped to [0, 1].
fn filtered_lab(ycc: [f32; 3], s: &Setup) -> [f32; 3] {
    let y = (ycc[0] + 16.0) / 116.0;
    let cx = ycc[1] / 500.0;
    let cz = ycc[2] / 200.0;
    let xyz = [(y + cx) * WHITE[0], y * WHITE[1], (y - cz) * WHITE[2]];
    let rgb = mat(&XYZ_TO_RGB, xyz).map(|v| {
        let v = if v > 0.0 { v } else { 0.0 };
        if v > 1.0 {
            1.0
        } else {
            v
        }
    });
    hunt(lab_of_xyz(mat(&RGB_TO_XYZ, rgb), s.third))
}

/// Intermediate rows per image row: the horizontal pass of the four
/// spatial filters and the three feature filters, for both images.
const ROWS: usize = 14;

#[derive(Default)]
struct Workspace {
    /// `h` rows of `ROWS` sub-rows of `w` values.
    inter: Vec<f32>,
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// `out[x] = sum over k of weights[k] * src[x + k]`, each sum taken from
/// k = 0 up, as the reference does.
fn convolve(out: &mut [f32], src: &[f32], weights: &[f32]) {
    out.fill(0.0);
    let n = out.len();
    for (k, &w) in weights.iter().enumerate() {
        for (o, &v) in out.iter_mut().zip(&src[k..k + n]) {
            *o += w * v;
        }
    }
}

/// Like [`convolve`] down a column: tap k reads row `rows(k)`.
fn convolve_rows<'a>(out: &mut [f32], weights: &[f32], rows: impl Fn(usize) -> &'a [f32]) {
    out.fill(0.0);
    for (k, &w) in weights.iter().enumerate() {
        for (o, &v) in out.iter_mut().zip(rows(k)) {
            *o += w * v;
        }
    }
}

/// Horizontal pass over rows `y0..` of both images into `band` (whole
/// rows of `ROWS * w` values).
fn horizontal(band: &mut [f32], y0: usize, images: [&[u8]; 2], w: usize, s: &Setup) {
    let (rc, rf) = (s.radius_color(), s.radius_feature());
    let pad = rc.max(rf);
    let pw = w + 2 * pad;
    // Padded (edge-clamped) rows of Y, Cx, Cz and the normalised Y.
    let mut p = vec![0.0f32; 4 * pw];
    for (r, out) in band.chunks_exact_mut(ROWS * w).enumerate() {
        let y = y0 + r;
        for (i, img) in images.iter().enumerate() {
            let row = &img[y * w * 3..(y + 1) * w * 3];
            let (py, rest) = p.split_at_mut(pw);
            let (pcx, rest) = rest.split_at_mut(pw);
            let (pcz, pn) = rest.split_at_mut(pw);
            for (q, px) in row.chunks_exact(3).enumerate() {
                let rgb = [0, 1, 2].map(|c| s.linear[px[c] as usize]);
                let xyz = mat(&RGB_TO_XYZ, rgb);
                let (x_, y_, z_) = (
                    xyz[0] * INV_WHITE[0],
                    xyz[1] * INV_WHITE[1],
                    xyz[2] * INV_WHITE[2],
                );
                let yy = 116.0 * y_ - 16.0;
                py[pad + q] = yy;
                pcx[pad + q] = 500.0 * (x_ - y_);
                pcz[pad + q] = 200.0 * (y_ - z_);
                pn[pad + q] = yy * (1.0f32 / 116.0) + 16.0f32 / 116.0;
            }
            for plane in [&mut *py, &mut *pcx, &mut *pcz, &mut *pn] {
                let (first, last) = (plane[pad], plane[pad + w - 1]);
                plane[..pad].fill(first);
                plane[pad + w..].fill(last);
            }
            let o = &mut out[i * 7 * w..(i + 1) * 7 * w];
            let (c, f) = (pad - rc, pad - rf);
            convolve(&mut o[0..w], &py[c..], &s.y);
            convolve(&mut o[w..2 * w], &pcx[c..], &s.cx);
            convolve(&mut o[2 * w..3 * w], &pcz[c..], &s.cz1);
            convolve(&mut o[3 * w..4 * w], &pcz[c..], &s.cz2);
            convolve(&mut o[4 * w..5 * w], &pn[f..], &s.dg);
            convolve(&mut o[5 * w..6 * w], &pn[f..], &s.ddg);
            convolve(&mut o[6 * w..7 * w], &pn[f..], &s.g);
        }
    }
}

/// Columns the vertical pass takes at a time: the source rows a strip
/// reads (2 r + 1 rows of `ROWS` sub-rows) then stay in the core's cache.
const STRIP: usize = 128;

/// For each row and strip of `STRIP` columns, whether any input pixel the
/// filters read for it differs between the images (`reach` pixels each
/// way). Where none does, both images' filtered values are the same
/// floats, so the error there is exactly 0 and the strip is skipped.
fn active_cells(images: [&[u8]; 2], w: usize, h: usize, reach: usize) -> Vec<bool> {
    let strips = w.div_ceil(STRIP);
    let mut row_differs = vec![false; h * strips];
    for y in 0..h {
        let (ra, rb) = (
            &images[0][y * w * 3..(y + 1) * w * 3],
            &images[1][y * w * 3..(y + 1) * w * 3],
        );
        if ra == rb {
            continue;
        }
        for k in 0..strips {
            let x0 = (k * STRIP).saturating_sub(reach);
            let x1 = ((k + 1) * STRIP + reach).min(w);
            row_differs[y * strips + k] = ra[x0 * 3..x1 * 3] != rb[x0 * 3..x1 * 3];
        }
    }
    let mut active = vec![false; h * strips];
    for y in 0..h {
        let (lo, hi) = (y.saturating_sub(reach), (y + reach).min(h - 1));
        for k in 0..strips {
            active[y * strips + k] = (lo..=hi).any(|yy| row_differs[yy * strips + k]);
        }
    }
    active
}

/// Vertical pass and the per-pixel error for rows `y0..` into `band`,
/// whose values start at 0; strips that are not `active` stay 0.
fn vertical(
    band: &mut [f32],
    y0: usize,
    inter: &[f32],
    active: &[bool],
    w: usize,
    h: usize,
    s: &Setup,
) {
    let strips = w.div_ceil(STRIP);
    let (rc, rf) = (s.radius_color() as isize, s.radius_feature() as isize);
    let mut acc = vec![0.0f32; 16 * STRIP];
    let norm = 1.0f32 / 2.0f32.sqrt();
    let one = black_box(1.0f32);
    for x0 in (0..w).step_by(STRIP) {
        let sw = STRIP.min(w - x0);
        for (r, out) in band.chunks_exact_mut(w).enumerate() {
            if !active[(y0 + r) * strips + x0 / STRIP] {
                continue;
            }
            let y = (y0 + r) as isize;
            let sub = |row: isize, radius: isize, k: usize, c: usize| {
                let yy = (row + k as isize - radius).clamp(0, h as isize - 1) as usize;
                let start = (yy * ROWS + c) * w + x0;
                &inter[start..start + sw]
            };
            for i in 0..2 {
                let a = &mut acc[i * 8 * sw..(i + 1) * 8 * sw];
                let c = i * 7;
                let (ay, rest) = a.split_at_mut(sw);
                let (acx, rest) = rest.split_at_mut(sw);
                let (az1, rest) = rest.split_at_mut(sw);
                let (az2, rest) = rest.split_at_mut(sw);
                let (adx, rest) = rest.split_at_mut(sw);
                let (addx, rest) = rest.split_at_mut(sw);
                let (ady, addy) = rest.split_at_mut(sw);
                convolve_rows(ay, &s.y, |k| sub(y, rc, k, c));
                convolve_rows(acx, &s.cx, |k| sub(y, rc, k, c + 1));
                convolve_rows(az1, &s.cz1, |k| sub(y, rc, k, c + 2));
                convolve_rows(az2, &s.cz2, |k| sub(y, rc, k, c + 3));
                convolve_rows(adx, &s.g, |k| sub(y, rf, k, c + 4));
                convolve_rows(addx, &s.g, |k| sub(y, rf, k, c + 5));
                convolve_rows(ady, &s.dg, |k| sub(y, rf, k, c + 6));
                convolve_rows(addy, &s.ddg, |k| sub(y, rf, k, c + 6));
            }
            let (ra, ta) = acc[..16 * sw].split_at(8 * sw);
            for (x, o) in out[x0..x0 + sw].iter_mut().enumerate() {
                let at = |a: &[f32], c: usize| a[c * sw + x];
                *o = pixel_error(
                    [at(ra, 0), at(ra, 1), at(ra, 2) + at(ra, 3)],
                    [at(ta, 0), at(ta, 1), at(ta, 2) + at(ta, 3)],
                    [4, 5, 6, 7].map(|c| at(ra, c)),
                    [4, 5, 6, 7].map(|c| at(ta, c)),
                    norm,
                    one,
                    s,
                );
            }
        }
    }
}

fn same<const N: usize>(a: [f32; N], b: [f32; N]) -> bool {
    a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits())
}

/// FLIP's error at one pixel from the filtered colours (YCxCz) and the
/// filtered features (dx, ddx, dy, ddy of the normalised Y) of both images.
fn pixel_error(
    rc3: [f32; 3],
    tc3: [f32; 3],
    fr: [f32; 4],
    ft: [f32; 4],
    norm: f32,
    one: f32,
    s: &Setup,
) -> f32 {
    let color = if same(rc3, tc3) {
        0.0
    } else {
        let d = hyab(filtered_lab(rc3, s), filtered_lab(tc3, s)).powf(s.gqc);
        if d < s.pccmax {
            d * (GPT / s.pccmax)
        } else {
            GPT + ((d - s.pccmax) / (s.cmax - s.pccmax)) * (1.0 - GPT)
        }
    };
    let feature = if same(fr, ft) {
        0.0
    } else {
        let edge = |v: [f32; 4]| (v[0] * v[0] + v[2] * v[2]).sqrt();
        let point = |v: [f32; 4]| (v[1] * v[1] + v[3] * v[3]).sqrt();
        let de = (edge(fr) - edge(ft)).abs();
        let dp = (point(fr) - point(ft)).abs();
        let m = if de > dp { de } else { dp };
        (norm * m).powf(s.gqf)
    };
    let e = one - feature;
    // 0^e is 0 for e > 0 and x^1 is x: the reference's powf gives the
    // same values in both cases.
    if color == 0.0 && e > 0.0 {
        0.0
    } else if feature == 0.0 {
        color
    } else {
        color.powf(e)
    }
}

/// Runs `work(band, first_row)` over bands of whole rows (`row` values
/// each) of `data`, on up to `threads` threads.
fn bands<F>(data: &mut [f32], row: usize, rows: usize, threads: usize, work: F)
where
    F: Fn(&mut [f32], usize) + Sync,
{
    let threads = threads.clamp(1, rows.max(1));
    if threads == 1 {
        work(data, 0);
        return;
    }
    let per = rows.div_ceil(threads);
    std::thread::scope(|scope| {
        for (k, band) in data.chunks_mut(per * row).enumerate() {
            let work = &work;
            scope.spawn(move || work(band, k * per));
        }
    });
}

/// FLIP's per-pixel error (0..1) between two RGB8 images of `width` by
/// `height` pixels (rows top to bottom, 3 bytes a pixel), row by row;
/// `threads` threads share the work.
pub fn error_map(
    reference: &[u8],
    test: &[u8],
    width: usize,
    height: usize,
    threads: usize,
) -> Vec<f32> {
    let (w, h) = (width, height);
    assert_eq!(reference.len(), w * h * 3, "reference is not {w}x{h} RGB8");
    assert_eq!(test.len(), w * h * 3, "test is not {w}x{h} RGB8");
    let mut out = vec![0.0f32; w * h];
    if w == 0 || h == 0 {
        return out;
    }
    let s = setup();
    WORKSPACE.with(|ws| {
        let mut ws = ws.borrow_mut();
        let need = h * ROWS * w;
        if ws.inter.len() < need {
            ws.inter.resize(need, 0.0);
        }
        let inter = &mut ws.inter[..need];
        bands(inter, ROWS * w, h, threads, |band, y0| {
            horizontal(band, y0, [reference, test], w, s)
        });
        let inter = &*inter;
        let active = active_cells(
            [reference, test],
            w,
            h,
            s.radius_color().max(s.radius_feature()),
        );
        bands(&mut out, w, h, threads, |band, y0| {
            vertical(band, y0, inter, &active, w, h, s)
        });
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(a: &[u8], b: &[u8], w: usize, h: usize) -> Vec<f32> {
        let (w, h) = (w as u32, h as u32);
        nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(w, h, a),
            nv_flip::FlipImageRgb8::with_data(w, h, b),
            nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        )
        .to_vec()
    }

    /// A deterministic byte noise (xorshift).
    fn noise(n: usize, seed: u32) -> Vec<u8> {
        let mut s = seed.max(1);
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                (s >> 24) as u8
            })
            .collect()
    }

    fn gradient(w: usize, h: usize) -> Vec<u8> {
        (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [
                    (x * 255 / w.max(1)) as u8,
                    (y * 255 / h.max(1)) as u8,
                    ((x + y) % 256) as u8,
                ]
            })
            .collect()
    }

    /// The map equals the reference implementation's bit for bit, on
    /// noise, on smooth images with a changed block, on sizes smaller than
    /// the filters, and with several threads.
    #[test]
    fn equals_the_reference_implementation() {
        let mut cases: Vec<(usize, usize, Vec<u8>, Vec<u8>)> = Vec::new();
        for (w, h, seed) in [(64, 48, 1), (37, 23, 2), (1, 1, 3), (5, 40, 4), (40, 3, 5)] {
            cases.push((w, h, noise(w * h * 3, seed), noise(w * h * 3, seed + 100)));
        }
        let (w, h) = (90, 70);
        let a = gradient(w, h);
        let mut b = a.clone();
        for y in 20..35 {
            for x in 30..50 {
                b[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&[250, 10, 40]);
            }
        }
        cases.push((w, h, a.clone(), b));
        cases.push((w, h, a.clone(), a));
        // Small changes in a frame wider and taller than the skipped
        // strips, at a corner and inside: most of it is skipped as equal.
        let (w, h) = (300, 200);
        let a = gradient(w, h);
        let mut b = a.clone();
        for (cx, cy) in [(0usize, 0usize), (150, 100), (299, 120), (20, 199)] {
            let i = (cy * w + cx) * 3;
            b[i..i + 3].copy_from_slice(&[255, 255, 0]);
        }
        cases.push((w, h, a, b));
        cases.push((w, h, vec![0; w * h * 3], vec![255; w * h * 3]));
        for (w, h, a, b) in &cases {
            let want = reference(a, b, *w, *h);
            for threads in [1, 3] {
                let got = error_map(a, b, *w, *h, threads);
                let bad = want
                    .iter()
                    .zip(&got)
                    .filter(|(p, q)| p.to_bits() != q.to_bits())
                    .count();
                let worst = want
                    .iter()
                    .zip(&got)
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0f32, f32::max);
                assert_eq!(
                    bad, 0,
                    "{w}x{h}, {threads} threads: {bad} pixels differ, by up to {worst}"
                );
            }
        }
    }
}
