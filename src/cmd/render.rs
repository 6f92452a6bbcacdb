//! `headmotion render`: speech (or a given track) animated and rendered to
//! PNG frames and/or a video. The command checks the flags, builds the
//! performance, opens the sinks and hands them to the library's render loop;
//! it reports progress and the outcome.

use super::args::{self, FrameRange, PerformArgs, ProgressKind, ViewArgs};
use super::batch;
use super::common::{load_head, warn_missing, Performer};
use super::exit::{bad, Failure};
use super::report;
use clap::Args;
use headmotion::render::Background;
use headmotion::render::{RenderConfig, Renderer};
use headmotion::rig::Rig;
use headmotion::sink::png::{frame_exists, remove_stale_partials};
use headmotion::sink::video::{ffmpeg_available, prepare_output, VideoSettings};
use headmotion::sink::{render_frames, FrameSink, PngSink, VideoError, VideoSink};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Speech (WAV, FLAC, MP3, Ogg, M4A, AIFF, CAF): drives the head and face,
    /// and is muxed into --video. Several files make a batch: each renders
    /// into DIR/STEM/ (or the `-o` path with `{stem}` replaced) and
    /// `--video` must name `{stem}`.
    pub audio: Vec<PathBuf>,
    /// A file listing more inputs, one path per line (blank lines and `#`
    /// comments skipped; relative paths from the list's folder).
    #[arg(long)]
    pub list: Option<PathBuf>,
    /// Output folder for frame_000000.png, frame_000001.png, ...
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value = "120", allow_hyphen_values = true, value_parser = args::fps)]
    pub fps: headmotion::track::FrameRate,
    /// Render only frames A to B inclusive (`A..B`, or `A..` to the end).
    #[arg(long, value_parser = args::frame_range)]
    pub frames: Option<FrameRange>,
    /// Render only the I-th of N equal parts of the clip (`I/N`), whatever
    /// its length; a part with no frame (N above the frame count) renders
    /// nothing and succeeds. For farms: N tasks cover any clip.
    #[arg(long, value_parser = args::part, conflicts_with = "frames")]
    pub part: Option<(u64, u64)>,
    /// Keep frames already in the output folder; render only the missing.
    #[arg(long)]
    pub resume: bool,
    /// Also encode a video: a file (through ffmpeg, audio muxed in), or `-`
    /// for YUV4MPEG2 on standard output.
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Progress report: `bar` (on a terminal), `json` (one object per line
    /// on standard error) or `none`.
    #[arg(long, value_enum, default_value = "bar")]
    pub progress: ProgressKind,
    /// No progress bar or summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// PNG encoder threads (default: the number of cores).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Renderers drawing alternate frames, each on a Vulkan device of its
    /// own, so that one bins its triangles while another shades (default:
    /// 2 on a machine of two or more cores, 1 for a single frame). The frames
    /// are the same byte for byte.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=8))]
    pub renderers: Option<u8>,
    #[command(flatten)]
    pub perform: PerformArgs,
    #[command(flatten)]
    pub view: ViewArgs,
}

/// Progress reporting for long commands.
enum Progress {
    Bar(indicatif::ProgressBar),
    Json {
        total: u64,
        done: u64,
        every: u64,
        /// The input, in a batch.
        file: Option<String>,
    },
    Silent,
}

impl Progress {
    fn new(kind: ProgressKind, quiet: bool, total: u64, file: Option<String>) -> Progress {
        match (kind, quiet) {
            (_, true) | (ProgressKind::None, _) => Progress::Silent,
            (ProgressKind::Json, _) => {
                report::event(
                    serde_json::json!({"event": "start", "frames": total}),
                    file.as_deref(),
                );
                Progress::Json {
                    total,
                    done: 0,
                    every: (total / 100).max(1),
                    file,
                }
            }
            (ProgressKind::Bar, _) => {
                let bar = indicatif::ProgressBar::new(total);
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}",
                    )
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                Progress::Bar(bar)
            }
        }
    }

    fn inc(&mut self) {
        match self {
            Progress::Bar(b) => b.inc(1),
            Progress::Json {
                total,
                done,
                every,
                file,
            } => {
                *done += 1;
                if (*done).is_multiple_of(*every) || *done == *total {
                    let v =
                        serde_json::json!({"event": "progress", "done": *done, "total": *total});
                    report::event(v, file.as_deref());
                }
            }
            Progress::Silent => {}
        }
    }

    fn finish(&self, summary: serde_json::Value, text: String) {
        match self {
            Progress::Bar(b) => {
                b.finish_and_clear();
                eprintln!("{text}");
            }
            Progress::Json { file, .. } => {
                let mut v = summary;
                v["event"] = "done".into();
                report::event(v, file.as_deref());
            }
            Progress::Silent => {}
        }
    }

    fn is_json(&self) -> bool {
        matches!(self, Progress::Json { .. })
    }
}

pub fn run(a: RenderArgs) -> Result<(), Failure> {
    // Errors are reported by `main` (or by the batch, for each input), in
    // the mode set here.
    report::set_json(a.progress == ProgressKind::Json && !a.quiet);
    report::set_quiet(a.quiet);
    render_all(&a)
}

/// What one render of a batch writes.
struct Job<'a> {
    audio: Option<&'a Path>,
    output: Option<PathBuf>,
    video: Option<PathBuf>,
    /// The input's name in progress events, in a batch.
    file: Option<String>,
}

fn render_all(a: &RenderArgs) -> Result<(), Failure> {
    if a.output.is_none() && a.video.is_none() {
        return Err(bad("give -o DIR for PNG frames and/or --video OUT"));
    }
    if a.resume && a.output.is_none() {
        return Err(bad("--resume continues a PNG sequence: give -o DIR"));
    }
    if a.video.is_some() && (a.resume || a.frames.is_some() || a.part.is_some()) {
        return Err(bad(
            "--video encodes the whole clip in one pass; render chunks (--frames, --part, --resume) as PNGs and encode them afterwards (headmotion encode)",
        ));
    }
    let inputs = batch::inputs(&a.audio, a.list.as_deref())?;
    let performer = Performer::new(&a.perform)?;
    let mut renderers = Vec::new();
    if inputs.len() <= 1 {
        let job = Job {
            audio: inputs.first().map(PathBuf::as_path),
            output: a.output.clone(),
            video: a.video.clone(),
            file: None,
        };
        return render(a, &job, &performer, &mut renderers, false);
    }
    if a.perform.track.is_some() {
        return Err(bad(
            "--track renders one given track: give one AUDIO file with it",
        ));
    }
    match a.video.as_deref() {
        Some(v) if v == Path::new("-") => {
            return Err(bad(
                "--video - streams one clip: give one AUDIO file, or name one video per input with {stem}",
            ))
        }
        Some(v) => batch::check_outputs(&inputs, v, "--video")?,
        None => batch::check_stems(&inputs)?,
    }
    batch::run_all(&inputs, a.quiet, |input| {
        let stem = batch::stem(input);
        let job = Job {
            audio: Some(input),
            output: a.output.as_ref().map(|d| {
                if d.to_string_lossy().contains("{stem}") {
                    batch::expand(d, &stem)
                } else {
                    d.join(&stem)
                }
            }),
            video: a.video.as_ref().map(|v| batch::expand(v, &stem)),
            file: Some(input.display().to_string()),
        };
        render(a, &job, &performer, &mut renderers, true)
    })
}

/// Warns when the video `out` will not have the frames' size (odd sizes
/// in H.264), saying the size it gets.
pub fn note_padding(out: &Path, width: u32, height: u32, alpha: bool) {
    let Ok(container) = headmotion::sink::video::Container::for_path(out) else {
        return;
    };
    let (w, h) = container.encoded_size(alpha, width, height);
    if (w, h) != (width, height) {
        report::warn(
            Some(&out.display().to_string()),
            &format!("H.264 needs even sides: the video is {w}x{h}, the {width}x{height} frames padded with black at the right and bottom (use an even --size, or .webm, to keep the size)"),
        );
    }
}

impl RenderArgs {
    /// How many renderers draw `frames` frames (`batch`: a batch's clips,
    /// however short) on a machine of `cores` cores: as many as
    /// `--renderers` asks, else two on two or more cores and one for a
    /// single frame. The second opens on the other core while the first does
    /// (about 0.17 s of a core each), so it pays even for short clips: on the
    /// 2-core development machine 24 frames at 512² took 559–575 ms on two
    /// against 569–680 ms on one (with two more raster threads, its best),
    /// 240 frames 1,845–1,897 ms against 1,868–1,938 ms, and the 10 s clip 5
    /// % less at 512² and 1080p (paired runs, docs/look.md).
    pub fn renderer_count(&self, cores: usize, frames: usize, batch: bool) -> usize {
        match self.renderers {
            Some(n) => usize::from(n),
            None if cores >= 2 && (batch || frames >= 2) => 2,
            None => 1,
        }
    }
}

/// Opens `count` renderers of `rig`, the extra ones on threads of their
/// own while the first opens.
fn open_renderers(rig: Rig, config: &RenderConfig, count: usize) -> Result<Vec<Renderer>, Failure> {
    std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..count)
            .map(|_| {
                let (rig, config) = (rig.clone(), config.clone());
                scope.spawn(move || Renderer::new(rig, config))
            })
            .collect();
        let mut renderers = vec![Renderer::new(rig, config.clone())?];
        for helper in helpers {
            let made = helper
                .join()
                .map_err(|_| Failure::Runtime("a renderer failed to open".into()))?;
            renderers.push(made?);
        }
        Ok(renderers)
    })
}

fn render(
    a: &RenderArgs,
    job: &Job,
    performer: &Performer,
    renderers: &mut Vec<Renderer>,
    batch: bool,
) -> Result<(), Failure> {
    let config = a.view.render_config();
    let to_stdout = job.video.as_deref() == Some(Path::new("-"));
    // A video that cannot be made fails now, before any frame is drawn.
    if let Some(v) = job.video.as_deref().filter(|_| !to_stdout) {
        prepare_output(v)?;
        let alpha = config.background == Background::Transparent;
        note_padding(v, config.width, config.height, alpha);
        if !ffmpeg_available() {
            return Err(VideoError::NoFfmpeg.into());
        }
    }
    let track = performer.perform(job.audio)?;
    let count = track.frame_count(a.fps);
    let (first, last) = match (&a.frames, a.part) {
        (Some(r), _) => r.within(count).map_err(bad)?,
        (None, Some(part)) => match args::part_frames(part, count) {
            Some(range) => range,
            None => {
                let (i, n) = part;
                let p = Progress::new(a.progress, a.quiet, 0, job.file.clone());
                p.finish(
                    serde_json::json!({"frames": 0, "skipped": 0, "part": format!("{i}/{n}"), "clip_frames": count}),
                    format!("headmotion: part {i}/{n} of a clip of {count} frames holds no frame; nothing to render"),
                );
                return Ok(());
            }
        },
        (None, None) => (0, count - 1),
    };
    if let Some(dir) = &job.output {
        std::fs::create_dir_all(dir).map_err(|e| {
            bad(format!(
                "{}: cannot create the output folder: {e}",
                dir.display()
            ))
        })?;
        remove_stale_partials(dir);
    }
    let todo: Vec<u64> = (first..=last)
        .filter(|k| !(a.resume && job.output.as_ref().is_some_and(|d| frame_exists(d, *k))))
        .collect();
    // The renderers, made once for the whole batch.
    if renderers.is_empty() {
        let mut rig = load_head(a.view.head.as_deref())?;
        rig.camera = a.view.camera(&rig);
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let count = a.renderer_count(cores, todo.len(), batch);
        *renderers = open_renderers(rig, &config, count)?;
        warn_missing(&renderers[0], a.view.head.as_deref());
    }
    // Track columns that name no canonical shape set the rig's own shapes.
    let names: Vec<String> = track.extra.iter().map(|(n, _)| n.clone()).collect();
    let lacking = renderers
        .iter_mut()
        .map(|r| r.set_extra_names(&names))
        .last()
        .unwrap_or_default();
    if let Some(name) = lacking.iter().find(|n| performer.is_rig_weight(n)) {
        return Err(bad(format!(
            "--weights: unknown shape `{name}`: not a canonical or ARKit name, nor a shape of {} (run `headmotion info` for the names)",
            a.view
                .head
                .as_deref()
                .map_or("the bundled head".to_string(), |p| p.display().to_string()),
        )));
    }
    if !lacking.is_empty() {
        report::warn(
            job.file.as_deref(),
            &format!(
                "ignoring track columns that name no shape of the rig: {}",
                report::first_of(&lacking, 8)
            ),
        );
    }
    let workers = a.workers.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(2)
    });
    let total = todo.len() as u64;
    let mut progress = Progress::new(
        a.progress,
        a.quiet || to_stdout && a.progress == ProgressKind::Bar,
        total,
        job.file.clone(),
    );
    let mut sinks: Vec<Box<dyn FrameSink>> = Vec::new();
    match &job.video {
        Some(_) if to_stdout => sinks.push(Box::new(VideoSink::y4m_stdout(
            config.width,
            config.height,
            a.fps,
        ))),
        Some(v) => sinks.push(Box::new(VideoSink::ffmpeg(
            v,
            &VideoSettings {
                width: config.width,
                height: config.height,
                fps: a.fps,
                audio: job.audio,
                alpha: config.background == Background::Transparent,
            },
        )?)),
        None => {}
    }
    if let Some(d) = &job.output {
        sinks.push(Box::new(PngSink::new(d, workers)));
    }
    let start = Instant::now();
    let mut pushed = Vec::new();
    let stop = super::interrupt::cooperate();
    let outcome = render_frames(renderers, &track, a.fps, &todo, sinks, stop, &mut |k| {
        pushed.push(k);
        progress.inc()
    });
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            // A failed render leaves no frames of its own behind.
            if let Some(dir) = &job.output {
                for k in pushed {
                    let _ = std::fs::remove_file(dir.join(headmotion::sink::frame_name(k)));
                }
            }
            return Err(e.into());
        }
    };
    let written = outcome.written;
    if outcome.interrupted {
        let message = format!(
            "interrupted: {written} of {total} frames written whole; run the same command with --resume to finish"
        );
        if progress.is_json() {
            report::event(
                serde_json::json!({"event": "interrupted", "written": written, "total": total, "message": message}),
                job.file.as_deref(),
            );
        }
        return Err(Failure::Interrupted(message));
    }
    let secs = start.elapsed().as_secs_f64();
    let skipped = last - first + 1 - total;
    let place = match (&job.output, &job.video) {
        (Some(d), Some(v)) => format!("{} and {}", d.display(), v.display()),
        (Some(d), None) => d.display().to_string(),
        (None, Some(v)) => v.display().to_string(),
        (None, None) => String::new(),
    };
    progress.finish(
        serde_json::json!({"frames": total, "skipped": skipped, "first": first, "last": last, "seconds": secs}),
        format!(
            "headmotion: wrote {total} frames ({first}..={last}{}) to {place} in {secs:.2} s ({:.1} frames/s)",
            if skipped > 0 { format!(", {skipped} already there") } else { String::new() },
            total as f64 / secs.max(1e-9)
        ),
    );
    Ok(())
}
