//! What several commands share: loading the model and the rig, building the
//! performance from the flags, warnings about the rig, progress reports.

use super::args::{LipSyncArg, PerformArgs};
use super::exit::{bad_input, Failure};
use super::report;
use headmotion::face::expression::FaceLayers;
use headmotion::face::mouth::MouthDriver;
use headmotion::face::{Rig, SHAPE_COUNT};
use headmotion::formats::ReadOptions;
use headmotion::model::{Method, Model, SynthParams};
use headmotion::perform::{perform_source, PerformanceParams, Source};
use headmotion::phones::{DecodeParams, Recogniser, Recognition, Transcript};
use headmotion::prosody::Prosody;
use headmotion::render::Renderer;
use headmotion::track::Track;
use std::path::Path;

/// Loads `--model` or the bundled model.
pub fn load_model(path: Option<&Path>) -> Result<Model, Failure> {
    match path {
        Some(p) => Model::read(p).map_err(bad_input),
        None => Model::bundled().map_err(|e| Failure::Runtime(format!("bundled model: {e}"))),
    }
}

/// The index of `--style NAME` in the model's styles; an unknown name,
/// a model without a motion library or the paper's method is an error
/// naming what there is.
pub fn resolve_style(
    model: &Model,
    style: Option<&str>,
    method: Method,
) -> Result<Option<usize>, Failure> {
    let Some(name) = style else {
        return Ok(None);
    };
    let Some(lib) = &model.library else {
        return Err(Failure::BadInput(format!(
            "--style {name}: this model has no motion library (it was trained by an older headmotion); train it again"
        )));
    };
    if method != Method::Units {
        return Err(Failure::BadInput(format!(
            "--style {name}: styles draw on the motion library, which --method paper does not use"
        )));
    }
    match lib.style_index(name) {
        Some(i) => Ok(Some(i)),
        None => {
            let names: Vec<&str> = lib.styles.iter().map(|s| s.name.as_str()).collect();
            Err(Failure::BadInput(if names.is_empty() {
                format!("--style {name}: the model has no styles")
            } else {
                format!(
                    "--style {name}: the model's styles are {}",
                    names.join(", ")
                )
            }))
        }
    }
}

/// Checks that `--method units` has a library to draw on.
pub fn check_method(model: &Model, method: Method) -> Result<(), Failure> {
    if method == Method::Units && model.library.is_none() {
        return Err(Failure::BadInput(
            "--method units: this model has no motion library (it was trained by an older headmotion); train it again or use --method paper".into(),
        ));
    }
    Ok(())
}

/// Loads `--head` or the bundled head.
pub fn load_head(path: Option<&Path>) -> Result<Rig, Failure> {
    match path {
        Some(_) => headmotion::face::bundled::load_head(path).map_err(bad_input),
        None => {
            headmotion::face::bundled::bundled_head().map_err(|e| Failure::Runtime(e.to_string()))
        }
    }
}

/// The model and the checked controls, loaded once and used for every
/// input of a batch.
pub struct Performer {
    model: Model,
    params: PerformanceParams,
    lip_sync: LipSyncArg,
    /// `--text`, possibly with `{stem}`.
    text: Option<std::path::PathBuf>,
    track: Option<std::path::PathBuf>,
    /// `--weights` names that are no canonical or ARKit shape: the rig's
    /// own shapes, carried as constant track columns.
    rig_weights: Vec<(String, f32)>,
    read: ReadOptions,
}

impl Performer {
    /// Loads the model and checks the controls of `p`.
    pub fn new(p: &PerformArgs) -> Result<Performer, Failure> {
        let model = load_model(p.model.as_deref())?;
        let synthesis = model.synthesis.with_overrides(&p.synth.overrides())?;
        let mut synth = SynthParams::new(&synthesis, p.seed);
        check_method(&model, synthesis.method)?;
        synth.style = resolve_style(&model, p.style.as_deref(), synthesis.method)?;
        let params = PerformanceParams {
            synth,
            face: headmotion::face::animate::FaceParams {
                seed: p.seed,
                blinks_per_minute: p.blinks_per_minute,
                mouth_gain: p.mouth_gain,
                gaze_spread_deg: p.gaze_spread,
                // Set per input by `run`, once it knows whether phones
                // were found.
                mouth: MouthDriver::Loudness,
                look_at: p.look_at,
            },
            motion_scale: p.motion_scale,
            keys: p.keys.clone(),
            segment: Default::default(),
            layers: FaceLayers {
                offsets: p
                    .weights
                    .canonical
                    .iter()
                    .any(|w| *w != 0.0)
                    .then_some(p.weights.canonical),
                expressions: p.expressions.clone(),
            },
        };
        params.check()?;
        if p.track.is_some() && !params.keys.is_empty() {
            return Err(Failure::BadInput(
                "--key shapes synthesized motion; it cannot be used with --track".into(),
            ));
        }
        if p.text.is_some() && p.lip_sync == LipSyncArg::Loudness {
            return Err(Failure::BadInput(
                "--text aligns phones for lip sync; it cannot be used with --lip-sync loudness"
                    .into(),
            ));
        }
        Ok(Performer {
            model,
            params,
            lip_sync: p.lip_sync,
            text: p.text.clone(),
            track: p.track.clone(),
            rig_weights: p.weights.rig.clone(),
            read: ReadOptions {
                head_joint: p.head_joint.clone(),
                ..Default::default()
            },
        })
    }

    /// The performance of `audio` (and/or the `--track`): the given track,
    /// or one synthesized from the audio (head from the model, face from the
    /// audio). Warnings are printed with the file they concern.
    pub fn perform(&self, audio: Option<&Path>) -> Result<Track, Failure> {
        if audio.is_none() && self.track.is_none() {
            return Err(Failure::BadInput(
                "nothing to animate: give an AUDIO file, or --track FILE".into(),
            ));
        }
        // The audio is streamed through the analysis, never held whole.
        let pitch = headmotion::pitch::PitchParams::default();
        let phones = self.lip_sync == LipSyncArg::Phones;
        let mut prosody = audio
            .map(|path| {
                warn_approximate_length(path);
                if phones {
                    headmotion::prosody::analyse_speech_file(path, &pitch)
                } else {
                    headmotion::prosody::analyse_wav_file(path, &pitch)
                }
                .map_err(bad_input)
            })
            .transpose()?;
        let mut params = self.params.clone();
        if let (Some(p), Some(path), true) = (prosody.as_mut(), audio, phones) {
            // Recordings that do not sound like speech, and those where
            // nothing was heard, keep the loudness mouth.
            if let Some(recognition) = recognise(p, path, self.text.as_deref())? {
                if !recognition.segments.is_empty() {
                    p.phones = recognition.segments;
                    params.face.mouth = MouthDriver::Phones;
                }
            }
        }
        let track = self
            .track
            .as_deref()
            .map(|path| headmotion::formats::read_track(path, &self.read).map_err(bad_input))
            .transpose()?;
        let (source, about) = match (track, prosody) {
            (Some(t), Some(pr)) => (Source::TrackWithAudio(t, pr), self.track.as_deref()),
            (Some(t), None) => (Source::Track(t), self.track.as_deref()),
            (None, Some(pr)) => (Source::Audio(pr), audio),
            (None, None) => unreachable!("checked above"),
        };
        let performance = perform_source(&self.model, source, &params).map_err(|e| match e {
            headmotion::perform::PerformError::Range(r) => r.into(),
            headmotion::perform::PerformError::KeyAfterEnd { .. } => {
                Failure::BadInput(format!("--key: {e}"))
            }
            other => bad_input(other),
        })?;
        let about = about.map(|p| p.display().to_string());
        for w in &performance.warnings {
            report::warn(about.as_deref(), w);
        }
        let mut track = performance.track;
        for (name, value) in &self.rig_weights {
            track
                .extra
                .push((name.clone(), vec![*value; track.times.len()]));
        }
        Ok(track)
    }

    /// Refuses `--weights` names that are not canonical shapes, for
    /// commands that write only the 46 canonical shapes.
    pub fn canonical_weights_only(&self, command: &str) -> Result<(), Failure> {
        match self.rig_weights.first() {
            Some((name, _)) => Err(Failure::BadInput(format!(
                "--weights: unknown shape `{name}`: {command} writes the 46 canonical shapes, so only canonical, short or ARKit names apply (`headmotion info` lists them)"
            ))),
            None => Ok(()),
        }
    }

    /// Whether `name` came from `--weights` (a rig shape it asked for).
    pub fn is_rig_weight(&self, name: &str) -> bool {
        self.rig_weights.iter().any(|(n, _)| n == name)
    }
}

/// The phones of `audio` (its prosody analysed), aligned from the
/// transcript `text` when given (`{stem}` naming each input's own file);
/// warnings are printed. `None`, with a warning, when the recording does
/// not sound like speech: the mouth then follows loudness.
pub fn recognise(
    prosody: &Prosody,
    audio: &Path,
    text: Option<&Path>,
) -> Result<Option<Recognition>, Failure> {
    let transcript = match text {
        Some(pattern) => {
            let path = super::batch::expand(pattern, &super::batch::stem(audio));
            Some(Transcript::read(&path).map_err(bad_input)?)
        }
        None => None,
    };
    if let Err(why) = prosody.speech_check() {
        report::warn(
            Some(&audio.display().to_string()),
            &format!("{why}; the mouth follows loudness instead of phones"),
        );
        return Ok(None);
    }
    let recogniser = Recogniser::bundled().map_err(bad_input)?;
    let recognition = recogniser.recognise(
        &prosody.cepstra,
        transcript.as_ref(),
        &DecodeParams::default(),
    );
    for w in &recognition.warnings {
        report::warn(None, w);
    }
    Ok(Some(recognition))
}

/// Creates the folders an output file goes into (not for `-`).
pub fn create_parent(output: &Path) -> Result<(), Failure> {
    match output.parent() {
        Some(dir) if output.as_os_str() != "-" && !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|e| {
                Failure::BadInput(format!("{}: cannot create the folder: {e}", dir.display()))
            })
        }
        _ => Ok(()),
    }
}

/// Warns, once, where the audio's end is known only approximately (a raw
/// ADTS `.aac` stream records no length).
pub fn warn_approximate_length(path: &Path) {
    if headmotion::audio::length_is_approximate(path) {
        report::warn(
            Some(&path.display().to_string()),
            "a raw AAC (ADTS) stream records no length, so its end is approximate, by up to one AAC frame (1024 samples); use M4A/MP4 or WAV for an exact length",
        );
    }
}

/// Notes, once, that the rig lacks some of the 46 shapes: a count and
/// where to see which (`info` lists them in the rig's terms); `-q`
/// silences it. `head` is the `--head` given.
pub fn warn_missing(renderer: &Renderer, head: Option<&Path>) {
    let missing = renderer.missing_shapes().len();
    if missing == 0 {
        return;
    }
    let info = match head {
        Some(p) => format!("headmotion info --head {}", p.display()),
        None => "headmotion info".to_string(),
    };
    let message = if missing == SHAPE_COUNT {
        format!("the rig drives none of the 46 shapes; only the head pose moves it (see {info})")
    } else {
        format!(
            "the rig drives {} of the 46 shapes; the others are ignored (see {info})",
            SHAPE_COUNT - missing
        )
    };
    report::note(None, &message);
}

/// Warns about weights given for shapes the rig lacks (by the names the
/// user gave them).
pub fn warn_unused_weights(renderer: &Renderer, weights: &[f32; SHAPE_COUNT]) {
    let unused: Vec<String> = renderer
        .missing_shapes()
        .iter()
        .filter(|&&s| weights[s] != 0.0)
        .map(|s| s.name().to_string())
        .collect();
    if !unused.is_empty() {
        report::warn(
            None,
            &format!(
                "--weights: the rig has no shape for {}; ignored",
                report::first_of(&unused, 8)
            ),
        );
    }
}
