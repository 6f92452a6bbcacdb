//! Flag groups shared by several commands, and the value parsers that check
//! a flag's text before anything else runs (no file is opened and the GPU is
//! not touched until every value has been accepted).

use clap::{Args, ValueEnum};
use headmotion::face::expression::Expression;
use headmotion::face::gaze::LookAt;
use headmotion::face::names::shape_targets;
use headmotion::face::SHAPE_COUNT;
use headmotion::formats::{ReadOptions, Torso};
use headmotion::model::hmm::Topology;
use headmotion::model::{Method, ModelConfig, SynthOverrides};
use headmotion::motion::Pose;
use headmotion::perform::Key;
use headmotion::render::{Background, BackgroundImage, LightPreset, RenderConfig};
use headmotion::track::FrameRate;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------
// Value parsers: each returns the checked value or says what was expected.

/// `WIDTHxHEIGHT`, both at least 1.
pub fn size(s: &str) -> Result<(u32, u32), String> {
    let err = || "expected WIDTHxHEIGHT, e.g. 512x512".to_string();
    let lower = s.to_ascii_lowercase();
    let (w, h) = lower.split_once('x').ok_or_else(err)?;
    let w: u32 = w.trim().parse().map_err(|_| err())?;
    let h: u32 = h.trim().parse().map_err(|_| err())?;
    if w == 0 || h == 0 {
        return Err("width and height must be at least 1 (WIDTHxHEIGHT)".into());
    }
    Ok((w, h))
}

/// `transparent`, an sRGB colour `#rrggbb`, a vertical gradient
/// `#top,#bottom`, or an image file (`.png`, `.jpg`, `.jpeg`), read here.
pub fn background(s: &str) -> Result<Background, String> {
    if s.eq_ignore_ascii_case("transparent") {
        return Ok(Background::Transparent);
    }
    let lower = s.to_ascii_lowercase();
    if [".png", ".jpg", ".jpeg"].iter().any(|e| lower.ends_with(e)) {
        return BackgroundImage::open(Path::new(s))
            .map(Background::Image)
            .map_err(|e| e.to_string());
    }
    let err = || {
        "expected `transparent`, a colour #rrggbb, a vertical gradient #rrggbb,#rrggbb (top, bottom) or an image FILE.png|jpg"
            .to_string()
    };
    let colour = |s: &str| -> Result<[u8; 3], String> {
        let hex = s.trim().strip_prefix('#').unwrap_or(s.trim());
        if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
            return Err(err());
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| err());
        Ok([byte(0)?, byte(2)?, byte(4)?])
    };
    match s.split_once(',') {
        Some((top, bottom)) => Ok(Background::Gradient {
            top: colour(top)?,
            bottom: colour(bottom)?,
        }),
        None => Ok(Background::Solid(colour(s)?)),
    }
}

/// A light preset by name.
pub fn light(s: &str) -> Result<LightPreset, String> {
    LightPreset::named(s).ok_or_else(|| {
        let names: Vec<&str> = LightPreset::ALL.iter().map(|p| p.name()).collect();
        format!("`{s}`: expected one of {}", names.join(", "))
    })
}

/// A camera orbit angle in degrees, -90..=90 (the bundled head keeps only
/// what some view in that range sees).
pub fn orbit_degrees(s: &str) -> Result<f32, String> {
    number_in(s, -90.0, 90.0, "an angle in degrees")
}

/// A camera pitch in degrees, -30..=30 (as for the yaw, the range the
/// bundled head is checked from).
pub fn orbit_pitch(s: &str) -> Result<f32, String> {
    number_in(s, -30.0, 30.0, "an angle in degrees")
}

/// Multisample anti-aliasing: 1 or 4.
pub fn msaa(s: &str) -> Result<u32, String> {
    match s.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err("expected 1 (off) or 4".into()),
    }
}

/// A finite number of degrees.
pub fn degrees(s: &str) -> Result<f32, String> {
    s.trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| "expected a finite number of degrees".into())
}

/// A frame rate: a whole number (`24`, `120`), an exact fraction
/// (`24000/1001`), or a decimal. The NTSC decimals `23.976`, `29.97`,
/// `47.952`, `59.94` and `119.88` mean the 1001 fractions editors expect;
/// other decimals are taken exactly (`12.5` = 25/2).
pub fn fps(s: &str) -> Result<FrameRate, String> {
    let err = || {
        "expected frames per second in (0, 10000]: a number (24, 29.97) or a fraction (24000/1001)"
            .to_string()
    };
    let s = s.trim();
    let (num, den) = if let Some((n, d)) = s.split_once('/') {
        let n: u64 = n.trim().parse().map_err(|_| err())?;
        let d: u64 = d.trim().parse().map_err(|_| err())?;
        (n, d)
    } else {
        let (whole, frac) = s.split_once('.').unwrap_or((s, ""));
        if whole.is_empty() && frac.is_empty()
            || !whole.chars().all(|c| c.is_ascii_digit())
            || !frac.chars().all(|c| c.is_ascii_digit())
            || frac.len() > 12
        {
            return Err(err());
        }
        // A decimal of two or more places that is an NTSC rate (N·1000/1001)
        // rounded to those places means that rate: 23.976, 23.98,
        // 23.976023976, 29.97, 59.94, 119.88.
        let value: f64 = s.parse().map_err(|_| err())?;
        let ntsc = [24_000u64, 30_000, 48_000, 60_000, 120_000, 240_000]
            .into_iter()
            .find(|n| {
                let exact = *n as f64 / 1001.0;
                frac.len() >= 2
                    && (value - exact).abs() <= 0.5 * 10f64.powi(-(frac.len() as i32)) + 1e-12
            });
        if let Some(n) = ntsc {
            (n, 1001)
        } else {
            let den = 10u64.pow(frac.len() as u32);
            let num = format!("{whole}{frac}").parse::<u64>().map_err(|_| err())?;
            (num, den)
        }
    };
    FrameRate::new(num, den).map_err(|_| err())
}

/// `YAW,PITCH` in degrees.
pub fn gaze(s: &str) -> Result<(f32, f32), String> {
    let err = || "expected YAW,PITCH in degrees, e.g. 10,-5".to_string();
    let (a, b) = s.split_once(',').ok_or_else(err)?;
    let a = degrees(a).map_err(|_| err())?;
    let b = degrees(b).map_err(|_| err())?;
    Ok((a, b))
}

/// `--look-at`: `camera` or `X,Y,Z` in metres about the eyes.
pub fn look_at(s: &str) -> Result<LookAt, String> {
    LookAt::parse(s)
}

/// `--weights`: canonical weights from canonical, short or ARKit names
/// (folded as rigs' names are), and the names that are none of those, to
/// be looked up among the rig's own shapes once the rig is loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct Weights {
    pub canonical: [f32; SHAPE_COUNT],
    pub rig: Vec<(String, f32)>,
}

/// `NAME=VALUE,...` with finite values.
pub fn weights(s: &str) -> Result<Weights, String> {
    let mut w = Weights {
        canonical: [0f32; SHAPE_COUNT],
        rig: Vec::new(),
    };
    for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("`{item}` is not NAME=VALUE"))?;
        let value: f32 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f32| v.is_finite())
            .ok_or_else(|| format!("`{item}`: the value is not a finite number"))?;
        let targets = shape_targets(name);
        if targets.is_empty() {
            w.rig.push((name.trim().to_string(), value));
        }
        for (i, gain) in targets {
            w.canonical[i] = value * gain;
        }
    }
    Ok(w)
}

/// `NAME[:INTENSITY][@START-END]`.
pub fn expression(s: &str) -> Result<Expression, String> {
    Expression::parse(s)
}

/// `TIME:PITCH,YAW,ROLL` (seconds, degrees).
pub fn key(s: &str) -> Result<Key, String> {
    let err = || "expected TIME:PITCH,YAW,ROLL, e.g. 2.5:10,-20,0".to_string();
    let (t, angles) = s.split_once(':').ok_or_else(err)?;
    let time: f64 = t.trim().parse().map_err(|_| err())?;
    let v: Vec<f32> = angles
        .split(',')
        .map(|a| a.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| err())?;
    if v.len() != 3 {
        return Err(err());
    }
    Key::new(time, Pose::new(v[0], v[1], v[2])).map_err(|_| err())
}

/// A frame range `A..B` or `A-B` (inclusive; the second is how render farms
/// write chunks), or `A..` (to the end).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u64,
    pub last: Option<u64>,
    /// As given, for messages.
    pub text: String,
}

pub fn frame_range(s: &str) -> Result<FrameRange, String> {
    let err = || "expected A..B or A-B (inclusive), A.. to the end, or one frame N".to_string();
    // One frame, as a farm's one-frame chunk names it.
    let single = (s.trim(), s.trim());
    let (a, b) = s
        .split_once("..")
        .or_else(|| s.split_once('-'))
        .or(s.trim().parse::<u64>().is_ok().then_some(single))
        .ok_or_else(err)?;
    let first: u64 = a.trim().parse().map_err(|_| err())?;
    let last: Option<u64> = if b.trim().is_empty() {
        None
    } else {
        Some(b.trim().parse().map_err(|_| err())?)
    };
    if last.is_some_and(|l| l < first) {
        return Err("the first frame is after the last".into());
    }
    Ok(FrameRange {
        first,
        last,
        text: s.to_string(),
    })
}

impl FrameRange {
    /// (first, last) inside a clip of `count` frames.
    pub fn within(&self, count: u64) -> Result<(u64, u64), String> {
        let last = self.last.unwrap_or(count.saturating_sub(1));
        if last >= count || self.first > last {
            return Err(format!(
                "--frames {}: the clip has frames 0..{} ({count} frames)",
                self.text,
                count.saturating_sub(1)
            ));
        }
        Ok((self.first, last))
    }
}

/// `I/N`: the I-th of N parts of a clip (1 ≤ I ≤ N).
pub fn part(s: &str) -> Result<(u64, u64), String> {
    let err = || "expected I/N, the I-th of N equal parts (1 <= I <= N)".to_string();
    let (i, n) = s.split_once('/').ok_or_else(err)?;
    let i: u64 = i.trim().parse().map_err(|_| err())?;
    let n: u64 = n.trim().parse().map_err(|_| err())?;
    if i == 0 || i > n {
        return Err(err());
    }
    Ok((i, n))
}

/// The frames `first..=last` of part `i` of `n` of a clip of `count`
/// frames, `None` when the part holds none (more parts than frames). The
/// parts are contiguous, cover the clip and differ in length by at most one.
pub fn part_frames((i, n): (u64, u64), count: u64) -> Option<(u64, u64)> {
    let at = |k: u64| (k as u128 * count as u128 / n as u128) as u64;
    let (first, end) = (at(i - 1), at(i));
    (end > first).then(|| (first, end - 1))
}

/// Pitch tracker overrides `NAME=VALUE,...`, checked.
pub fn pitch_params(s: &str) -> Result<headmotion::pitch::PitchParams, String> {
    let mut p = headmotion::pitch::PitchParams::default();
    headmotion::pitch::apply_overrides(&mut p, s).map_err(|e| e.to_string())?;
    Ok(p)
}

// ---------------------------------------------------------------------------
// Flag groups.

/// How progress is reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ProgressKind {
    /// A bar on standard error (only on a terminal).
    Bar,
    /// One JSON object per line on standard error.
    Json,
    /// Nothing.
    None,
}

/// What drives the mouth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LipSyncArg {
    /// Visemes of the phones heard in the audio (or aligned from --text).
    Phones,
    /// Loudness and spectral shape alone.
    Loudness,
}

/// How a decoded path becomes motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Windows of real motion that follow the decoded path (this project's).
    Units,
    /// Cluster means, key poses, squad and noise (the paper's).
    Paper,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Units => Method::Units,
            MethodArg::Paper => Method::Paper,
        }
    }
}

/// HMM topology.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TopologyArg {
    /// Left to right.
    #[value(alias = "left-to-right")]
    Lr,
    /// Every state reaches every state.
    #[value(alias = "eg")]
    Ergodic,
}

impl From<TopologyArg> for Topology {
    fn from(t: TopologyArg) -> Topology {
        match t {
            TopologyArg::Lr => Topology::Lr,
            TopologyArg::Ergodic => Topology::Ergodic,
        }
    }
}

#[derive(Args, Debug, Clone)]
pub struct CorpusArgs {
    /// BVH joint that is the head (case-insensitive).
    #[arg(long, default_value = "head")]
    pub head_joint: String,
    /// TRC marker the others are centred on.
    #[arg(long, default_value = "nose")]
    pub marker: String,
    /// BVH joint the head's rotation is taken relative to: `auto` (the
    /// head's first ancestor without `neck` in its name, the chest), `none`
    /// (the world: torso sway included) or a joint name.
    #[arg(long, default_value = "auto")]
    pub torso_joint: String,
    /// A motion style, NAME=TAKE[,TAKE...]: the takes whose `SOURCE/NAME`
    /// starts with one of the given prefixes (`beat2`, `styletalk/Obama`);
    /// repeat for more styles.
    #[arg(long = "define-style", value_name = "NAME=TAKES")]
    pub styles: Vec<String>,
}

impl CorpusArgs {
    /// The `--define-style` styles over `takes`; a style or prefix that
    /// matches no take is an error.
    pub fn styles(
        &self,
        takes: &[headmotion::corpus::Take],
    ) -> Result<Vec<headmotion::model::units::Style>, super::exit::Failure> {
        let bad = |m: String| super::exit::Failure::BadInput(m);
        let mut out: Vec<headmotion::model::units::Style> = Vec::new();
        for spec in &self.styles {
            let Some((name, prefixes)) = spec.split_once('=') else {
                return Err(bad(format!(
                    "--define-style {spec}: expected NAME=TAKE[,TAKE...]"
                )));
            };
            let name = name.trim();
            if name.is_empty() || out.iter().any(|s| s.name == name) {
                return Err(bad(format!(
                    "--define-style {spec}: {}",
                    if name.is_empty() {
                        "the style needs a name"
                    } else {
                        "a style of that name is defined already"
                    }
                )));
            }
            let mut indices = Vec::new();
            for prefix in prefixes.split(',').map(str::trim) {
                let found: Vec<usize> = takes
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| {
                        !prefix.is_empty() && format!("{}/{}", t.source, t.name).starts_with(prefix)
                    })
                    .map(|(i, _)| i)
                    .collect();
                if found.is_empty() {
                    return Err(bad(format!(
                        "--define-style {spec}: no take is `{prefix}`… (takes are named SOURCE/NAME, e.g. {}/{})",
                        takes.first().map_or("", |t| t.source.as_str()),
                        takes.first().map_or("", |t| t.name.as_str())
                    )));
                }
                indices.extend(found);
            }
            indices.sort_unstable();
            indices.dedup();
            out.push(headmotion::model::units::Style {
                name: name.to_string(),
                takes: indices,
            });
        }
        Ok(out)
    }

    pub fn options(&self) -> headmotion::corpus::CorpusOptions {
        let torso = match self.torso_joint.to_ascii_lowercase().as_str() {
            "auto" => Torso::Auto,
            "none" => Torso::Global,
            _ => Torso::Joint(self.torso_joint.clone()),
        };
        headmotion::corpus::CorpusOptions {
            read: ReadOptions {
                head_joint: self.head_joint.clone(),
                reference_marker: self.marker.clone(),
                torso,
            },
            ..Default::default()
        }
    }
}

#[derive(Args, Debug, Clone)]
pub struct SynthOptionArgs {
    /// How the decoded cluster path becomes motion: `units` (real motion
    /// windows from the training takes) or `paper` (cluster means, key
    /// poses, squad and noise, as Busso et al. 2005). Default: the model's.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Key poses per second before squad smoothing (default: the model's).
    #[arg(long)]
    pub keyframe_rate: Option<f64>,
    /// Uniform noise amplitude per angle, degrees (default: the model's).
    #[arg(long)]
    pub noise: Option<f64>,
    /// Exponent on the bigram (default: the model's).
    #[arg(long)]
    pub grammar_weight: Option<f64>,
    /// Log-score added per cluster change; negative = fewer changes
    /// (default: the model's).
    #[arg(long, allow_hyphen_values = true)]
    pub insertion_penalty: Option<f64>,
}

impl SynthOptionArgs {
    pub fn overrides(&self) -> SynthOverrides {
        SynthOverrides {
            method: self.method.map(Method::from),
            keyframe_rate: self.keyframe_rate,
            noise_deg: self.noise,
            grammar_weight: self.grammar_weight,
            insertion_penalty: self.insertion_penalty,
        }
    }
}

/// The model's structure (the paper's K, S, M and topology).
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// K: pose clusters (LBG codebook size).
    #[arg(long, default_value_t = 16)]
    pub clusters: usize,
    /// S: states per cluster HMM.
    #[arg(long, default_value_t = 3)]
    pub states: usize,
    /// M: Gaussians per state.
    #[arg(long, default_value_t = 2)]
    pub mixtures: usize,
    #[arg(long, value_enum, default_value = "lr")]
    pub topology: TopologyArg,
}

impl ModelArgs {
    /// The checked configuration.
    pub fn config(&self) -> Result<ModelConfig, super::exit::Failure> {
        let config = ModelConfig {
            clusters: self.clusters,
            states: self.states,
            mixtures: self.mixtures,
            topology: self.topology.into(),
        };
        config.validate()?;
        Ok(config)
    }
}

#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = size)]
    pub size: (u32, u32),
    /// `transparent` (alpha = coverage), an sRGB colour `#rrggbb`, a
    /// vertical gradient `#rrggbb,#rrggbb` (top, bottom), or an image file
    /// FILE.png|jpg scaled to cover the frame.
    #[arg(long, default_value = "#282c34", value_parser = background)]
    pub background: Background,
    /// Lighting: portrait, studio (three-point), soft (overcast), dramatic
    /// (hard side light) or rim (back lights). The lights turn with the
    /// camera.
    #[arg(long, default_value = "portrait", value_parser = light)]
    pub light: LightPreset,
    /// The bundled head's hair: short (strands on shells) or none (a bald
    /// scalp).
    #[arg(long, value_enum, default_value = "short")]
    pub hair: HairArg,
    /// Orbit the camera about the head, degrees: + moves it toward the
    /// subject's left (viewer's right), so 45 is a three-quarter view of
    /// the left cheek and 90 its profile.
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = orbit_degrees)]
    pub camera_yaw: f32,
    /// Raise (+) or lower the orbiting camera, degrees; it keeps looking
    /// at the head.
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = orbit_pitch)]
    pub camera_pitch: f32,
    /// Multisample anti-aliasing: 1 (off) or 4.
    #[arg(long, default_value = "1", value_parser = msaa)]
    pub msaa: u32,
    /// Rig: .glb/.gltf, a folder with neutral.obj and shape OBJs, or one
    /// .obj. Default: the bundled 46-blendshape head.
    #[arg(long)]
    pub head: Option<PathBuf>,
    /// Frame the face, the head or head and shoulders, centred, filling
    /// the frame at its aspect ratio (default: the rig's own camera).
    #[arg(long, value_enum)]
    pub framing: Option<FramingArg>,
    /// Vertical field of view of the camera, degrees (with --framing the
    /// distance follows; default: the rig camera's, or 24 with --framing).
    #[arg(long, value_parser = fov)]
    pub fov: Option<f32>,
    /// Level of detail: how many output pixels the simplified mesh may
    /// stray from the full one, 0 to 4 (0: draw every triangle).
    #[arg(long, default_value_t = headmotion::render::DEFAULT_LOD_PIXELS, value_parser = lod_pixels)]
    pub lod: f32,
}

/// A level-of-detail error bound in pixels, 0..=4.
pub fn lod_pixels(s: &str) -> Result<f32, String> {
    number_in(s, 0.0, 4.0, "an error in pixels")
}

/// A number in `lo..=hi`; the error names `what` was expected.
fn number_in(s: &str, lo: f32, hi: f32, what: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("`{s}`: expected {what}, {lo} to {hi}")),
    }
}

/// `--hair`: the bundled head's hair or a bald scalp.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum HairArg {
    Short,
    None,
}

/// What `--framing` shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FramingArg {
    /// Brows to chin.
    Face,
    /// The whole head.
    Head,
    /// Head and shoulders.
    Bust,
}

/// A vertical field of view in degrees, 1..=120.
pub fn fov(s: &str) -> Result<f32, String> {
    number_in(s, 1.0, 120.0, "a field of view in degrees")
}

impl ViewArgs {
    /// The rig's camera with `--framing` and `--fov` applied.
    pub fn camera(&self, rig: &headmotion::face::Rig) -> headmotion::face::Camera {
        use headmotion::face::Framing;
        let aspect = self.size.0 as f32 / self.size.1.max(1) as f32;
        let camera = match self.framing {
            Some(f) => rig.framed_camera(
                match f {
                    FramingArg::Face => Framing::Face,
                    FramingArg::Head => Framing::Head,
                    FramingArg::Bust => Framing::Bust,
                },
                aspect,
                self.fov.unwrap_or(24.0).to_radians(),
            ),
            // An explicit --fov is the vertical field as given; the rig's
            // own is fitted to tall frames.
            None => match self.fov {
                Some(fov) => headmotion::face::Camera {
                    yfov: fov.to_radians(),
                    ..rig.camera
                },
                None => rig.camera.fitted(aspect),
            },
        };
        if self.camera_yaw == 0.0 && self.camera_pitch == 0.0 {
            return camera;
        }
        let (lo, hi) = rig.framing_box(Framing::Head);
        camera.orbited((lo + hi) * 0.5, self.camera_yaw, self.camera_pitch)
    }

    pub fn render_config(&self) -> RenderConfig {
        RenderConfig {
            width: self.size.0,
            height: self.size.1,
            msaa: self.msaa,
            background: self.background.clone(),
            lod_pixels: self.lod,
            light: self.light,
            hair: self.hair == HairArg::Short,
            detail: Default::default(),
        }
    }
}

/// What shapes a performance: the head track's source and the controls.
#[derive(Args, Debug, Clone)]
pub struct PerformArgs {
    /// Render this head track instead of synthesizing one: track CSV
    /// (optionally with weight and gaze columns), Live Link Face CSV (its
    /// ARKit curves drive the face), BVH (joint `--head-joint`) or TRC.
    #[arg(long)]
    pub track: Option<PathBuf>,
    /// BVH joint that is the head, for `--track X.bvh`.
    #[arg(long, default_value = "head")]
    pub head_joint: String,
    /// Head-motion model (default: the bundled model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Motion style of the model to draw from (`info --model` lists them; the
    /// bundled model: `calm`, `lively`). Default: every training take.
    #[arg(long)]
    pub style: Option<String>,
    /// Seed of every random choice (noise, blinks, gaze).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Head-motion intensity: 0 keeps the head still, 1 as synthesized.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub motion_scale: f32,
    /// A pose the head passes through, TIME:PITCH,YAW,ROLL (seconds,
    /// degrees); repeat for more.
    #[arg(long = "key", allow_hyphen_values = true, value_parser = key)]
    pub keys: Vec<Key>,
    /// Mean blinks per minute (0: none).
    #[arg(long, default_value_t = 20.0)]
    pub blinks_per_minute: f64,
    /// Spread of gaze shifts in degrees (0: eyes on the camera).
    #[arg(long, default_value_t = 3.0)]
    pub gaze_spread: f64,
    /// Scales the mouth animation (0: closed).
    #[arg(long, default_value_t = 1.0)]
    pub mouth_gain: f32,
    /// Transcript of the speech (plain UTF-8 text, like Rhubarb's dialog
    /// file): its words are aligned to the audio for lip sync. In a batch,
    /// `{stem}` in the path names each input's own file.
    #[arg(long)]
    pub text: Option<PathBuf>,
    /// What drives the mouth: the phones recognised in the audio (or the
    /// `--text` aligned to it), or the loudness alone (the older mouth).
    #[arg(long, value_enum, default_value_t = LipSyncArg::Phones)]
    pub lip_sync: LipSyncArg,
    /// Blendshape weights added to every frame, NAME=VALUE,... (names as
    /// `still --weights`: canonical, short, ARKit, or the rig's own for
    /// `render`); the sum with the speech is clamped to 0..1.
    #[arg(long, default_value = "", value_parser = weights)]
    pub weights: Weights,
    /// An expression layered on the speech, NAME[:INTENSITY][@START-END]
    /// (smile, frown, surprise, concern; intensity 0..1, default 1; seconds,
    /// END left out: to the end; no span: the whole clip); repeatable.
    #[arg(long = "expression", value_parser = expression)]
    pub expressions: Vec<Expression>,
    /// Where the eyes address: `camera`, or a point X,Y,Z in metres about
    /// the point between the eyes (+X the subject's left, +Y up, +Z toward
    /// the default camera).
    #[arg(long, default_value = "camera", allow_hyphen_values = true, value_parser = look_at)]
    pub look_at: LookAt,
    #[command(flatten)]
    pub synth: SynthOptionArgs,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rates_parse_to_exact_fractions() {
        for (text, num, den) in [
            ("120", 120, 1),
            ("24", 24, 1),
            ("24000/1001", 24_000, 1001),
            ("30000/1001", 30_000, 1001),
            ("60000/1001", 60_000, 1001),
            ("23.976", 24_000, 1001),
            ("29.97", 30_000, 1001),
            ("59.94", 60_000, 1001),
            ("12.5", 25, 2),
            ("25.0", 25, 1),
            // Long decimals of the NTSC rates, as tools print them.
            ("23.976023976", 24_000, 1001),
            ("23.976024", 24_000, 1001),
            ("23.98", 24_000, 1001),
            ("29.97002997", 30_000, 1001),
            ("59.9400599401", 60_000, 1001),
            ("119.88011988", 120_000, 1001),
            // Near an NTSC rate but not it at the places given.
            ("23.97", 2397, 100),
            ("24.00", 24, 1),
            ("23.9760", 24_000, 1001),
        ] {
            let r = fps(text).unwrap();
            assert_eq!((r.num(), r.den()), (num, den), "{text}");
        }
        for bad in ["0", "-1", "x", "1/0", "20000", "", ".", "1e3", "24/"] {
            assert!(fps(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn frame_ranges_in_both_spellings() {
        for (text, first, last) in [
            ("0..239", 0, Some(239)),
            ("0-239", 0, Some(239)),
            ("240-479", 240, Some(479)),
            ("5..", 5, None),
            ("5-", 5, None),
            ("12", 12, Some(12)),
        ] {
            let r = frame_range(text).unwrap();
            assert_eq!((r.first, r.last), (first, last), "{text}");
        }
        for bad in ["9..3", "9-3", "x", "-3", "1..2..3"] {
            assert!(frame_range(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn parts_cover_any_clip_without_overlap() {
        for count in [1u64, 2, 7, 89, 240, 1001] {
            for n in [1u64, 2, 3, 8, 100, 2000] {
                let mut next = 0;
                for i in 1..=n {
                    if let Some((first, last)) = part_frames((i, n), count) {
                        assert_eq!(first, next, "{i}/{n} of {count}");
                        assert!(last - first < count.div_ceil(n), "{i}/{n} of {count}");
                        next = last + 1;
                    }
                }
                assert_eq!(next, count, "{n} parts of {count}");
            }
        }
        assert_eq!(part("3/8"), Ok((3, 8)));
        for bad in ["0/8", "9/8", "3", "a/b", "1/0"] {
            assert!(part(bad).is_err(), "{bad}");
        }
    }
}
