//! `headmotion lipsync-eval`: lip sync scored on speech whose words are
//! known. On a folder of recordings with transcripts (X.wav with X.txt, or
//! one `--text` for all): the phones heard against the transcript aligned
//! (phone error rate), and whether the lips close inside the aligned p, b,
//! m phones and stay open in vowels, without and with the transcript. With
//! `--espeak`: word-timed synthetic speech (each word spoken alone by
//! espeak-ng, joined with 40 ms gaps, so every onset is known) scored on
//! lips shut within −60..+30 ms of each p/b/m word onset and on lips shut
//! inside words without p/b/m, in several voices and rates, with today's
//! recogniser beside the one before the noise floor and the feature
//! adaptation. Also the mouth stage's speed.

use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::audio::{read_wav, resample, Audio};
use headmotion::eval::lipsync::{
    closure_counts, lips_shut, onset_counts, phone_error_rate, ClosureCounts, OnsetCounts,
    TimedWord,
};
use headmotion::face::animate::{animate, FaceParams};
use headmotion::face::mouth::MouthDriver;
use headmotion::phones::frontend::{Frontend, CEPSTRA};
use headmotion::phones::{DecodeParams, Phone, PhoneSegment, Recogniser, Transcript};
use headmotion::prosody::Prosody;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct LipsyncEvalArgs {
    /// Folder of X.wav (any format `synth` reads) with transcripts X.txt.
    pub folder: Option<PathBuf>,
    /// One transcript for every recording of the folder.
    #[arg(long)]
    pub text: Option<PathBuf>,
    /// Also score word-timed test speech made with espeak-ng.
    #[arg(long)]
    pub espeak: bool,
}

/// espeak-ng voices and rates (words per minute; 175 is its default) of
/// the synthetic test.
const VOICES: [(&str, u32); 5] = [
    ("en", 175),
    ("en-us", 175),
    ("en+f3", 175),
    ("en-us", 130),
    ("en-us", 230),
];

/// The recogniser before the noise floor and the adaptation (`false`: the
/// front end without the floor; the p/b/m bonus it had), and today's. With
/// `LIPS_SWEEP` set (a development switch), also each part alone and
/// nearby settings.
fn variants() -> Vec<(&'static str, bool, DecodeParams)> {
    let today = DecodeParams::default();
    let before = DecodeParams {
        adaptation_passes: 0,
        bilabial_bonus: 8.0,
        ..today
    };
    let mut v = vec![("before", false, before), ("today", true, today)];
    if std::env::var_os("LIPS_SWEEP").is_some() {
        let adapted = DecodeParams {
            adaptation_passes: 1,
            ..before
        };
        let passes = DecodeParams {
            adaptation_passes: 2,
            ..today
        };
        let bonus = |b| DecodeParams {
            bilabial_bonus: b,
            ..today
        };
        v.extend([
            ("floor only", true, before),
            ("adaptation only, bonus 8", false, adapted),
            ("floor and adaptation, bonus 8", true, adapted),
            ("2 rounds of adaptation", true, passes),
            ("bonus 16", true, bonus(16.0)),
        ]);
    }
    v
}

/// Cepstra of a 16 kHz signal without the front end's noise floor.
fn cepstra_without_floor(samples: &[f32]) -> Vec<[f32; CEPSTRA]> {
    let mut f = Frontend::new().without_noise_floor();
    f.push(samples);
    f.cepstra
}

/// Sentences of the synthetic test, rich in p, b and m.
const SENTENCES: [&str; 10] = [
    "mama made me a marmalade pie by the bay",
    "peter piper picked a peck of pickled peppers",
    "bob bought a big blue boat",
    "my mother baked bread in the morning",
    "please put the book back on the bottom shelf",
    "the man met his brother at the market",
    "maybe the best band will play music tonight",
    "paul moved the piano past the window",
    "she sells sea shells on the sea shore",
    "twelve little dogs ran across the yard",
];

pub fn run(a: LipsyncEvalArgs) -> Result<(), Failure> {
    if a.folder.is_none() && !a.espeak {
        return Err(bad(
            "give a FOLDER of recordings with transcripts, or --espeak",
        ));
    }
    let rec = Recogniser::bundled().map_err(bad_input)?;
    if let Some(folder) = &a.folder {
        natural(rec, folder, a.text.as_deref())?;
    }
    if a.espeak {
        synthetic(rec)?;
    }
    Ok(())
}

/// The face's lips-shut frames for `prosody` with `phones`.
fn shut_with(prosody: &Prosody, phones: &[PhoneSegment]) -> Vec<bool> {
    let mut p = prosody.clone();
    p.phones = phones.to_vec();
    let params = FaceParams {
        mouth: MouthDriver::Phones,
        ..Default::default()
    };
    lips_shut(&animate(&p, &params).weights)
}

fn natural(rec: &Recogniser, folder: &Path, text: Option<&Path>) -> Result<(), Failure> {
    let mut wavs: Vec<PathBuf> = std::fs::read_dir(folder)
        .map_err(|e| bad(format!("{}: cannot list: {e}", folder.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("wav")))
        .collect();
    wavs.sort();
    let shared = text.map(Transcript::read).transpose().map_err(bad_input)?;
    println!("| recording | seconds | phones | PER % (heard vs aligned) | p/b/m closed, no text % | with text % | vowels shut, no text % | with text % | mouth stage × real time |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut free_all, mut text_all) = (ClosureCounts::default(), ClosureCounts::default());
    let (mut per_sum, mut phones_sum, mut seconds_sum, mut time_sum) = (0.0, 0usize, 0.0, 0.0);
    let params = DecodeParams::default();
    // The other recognisers' closures and phone errors, without the text.
    let others: Vec<_> = variants().into_iter().filter(|v| v.0 != "today").collect();
    let mut other_counts = vec![(ClosureCounts::default(), 0.0); others.len()];
    for wav in &wavs {
        let transcript = match &shared {
            Some(t) => t.clone(),
            None => {
                let own = wav.with_extension("txt");
                if !own.exists() {
                    continue;
                }
                Transcript::read(&own).map_err(bad_input)?
            }
        };
        let prosody = headmotion::prosody::analyse_speech_file(wav, &Default::default())
            .map_err(bad_input)?;
        let seconds = prosody.len() as f64 / prosody.frame_rate;
        let start = Instant::now();
        let emissions = rec.emissions(&prosody.cepstra, &params);
        let heard = rec.recognise_emissions(&emissions, None, &params);
        let shut_free = shut_with(&prosody, &heard.segments);
        let elapsed = start.elapsed().as_secs_f64();
        let aligned = rec.recognise_emissions(&emissions, Some(&transcript), &params);
        for w in &aligned.warnings {
            eprintln!("headmotion: warning: {}: {w}", wav.display());
        }
        if !aligned.aligned {
            continue;
        }
        let reference = &aligned.segments;
        let per = phone_error_rate(&heard.segments, reference);
        let free = closure_counts(reference, &shut_free, prosody.frame_rate);
        let count = reference.iter().filter(|p| p.phone != Phone::Sil).count();
        let audio = headmotion::audio::read_audio_file(wav).map_err(bad_input)?;
        let unfloored =
            cepstra_without_floor(&resample(&audio, headmotion::phones::frontend::RATE).samples);
        for ((_, floor, p), (counts, per_other)) in others.iter().zip(other_counts.iter_mut()) {
            let cepstra = if *floor { &prosody.cepstra } else { &unfloored };
            let r = rec.recognise(cepstra, None, p);
            counts.add(&closure_counts(
                reference,
                &shut_with(&prosody, &r.segments),
                prosody.frame_rate,
            ));
            *per_other += phone_error_rate(&r.segments, reference) * count as f64;
        }
        let with = closure_counts(
            reference,
            &shut_with(&prosody, reference),
            prosody.frame_rate,
        );
        println!(
            "| {} | {seconds:.1} | {count} | {per:.1} | {:.1} ({}/{}) | {:.1} | {:.1} | {:.1} | {:.0} |",
            wav.file_name().map(|n| n.to_string_lossy()).unwrap_or_default(),
            free.bilabial_pct(),
            free.bilabials_closed,
            free.bilabials,
            with.bilabial_pct(),
            free.vowel_shut_pct(),
            with.vowel_shut_pct(),
            seconds / elapsed
        );
        free_all.add(&free);
        text_all.add(&with);
        per_sum += per * count as f64;
        phones_sum += count;
        seconds_sum += seconds;
        time_sum += elapsed;
    }
    if phones_sum == 0 {
        return Err(bad(format!(
            "{}: no recording with a transcript that aligns",
            folder.display()
        )));
    }
    println!(
        "| all | {seconds_sum:.1} | {phones_sum} | {:.1} | {:.1} ({}/{}) | {:.1} | {:.1} | {:.1} | {:.0} |",
        per_sum / phones_sum as f64,
        free_all.bilabial_pct(),
        free_all.bilabials_closed,
        free_all.bilabials,
        text_all.bilabial_pct(),
        free_all.vowel_shut_pct(),
        text_all.vowel_shut_pct(),
        seconds_sum / time_sum
    );
    for ((label, _, _), (c, per_other)) in others.iter().zip(&other_counts) {
        println!(
            "| all, recogniser {label} | {seconds_sum:.1} | {phones_sum} | {:.1} | {:.1} ({}/{}) | | {:.1} | | |",
            per_other / phones_sum as f64,
            c.bilabial_pct(),
            c.bilabials_closed,
            c.bilabials,
            c.vowel_shut_pct(),
        );
    }
    Ok(())
}

/// One word spoken by espeak-ng in `voice` at `rate` words per minute,
/// silence trimmed.
fn speak(word: &str, voice: &str, rate: u32) -> Result<Audio, Failure> {
    let rate = rate.to_string();
    let out = std::process::Command::new("espeak-ng")
        .args(["--stdout", "-v", voice, "-s", rate.as_str(), word])
        .output()
        .map_err(|e| bad(format!("espeak-ng: cannot run it ({e}); install espeak-ng")))?;
    if !out.status.success() {
        return Err(bad(format!(
            "espeak-ng failed on {word:?} in voice {voice}"
        )));
    }
    // espeak-ng leaves the WAV sizes unset when writing to a pipe; patch
    // them from the length.
    let mut bytes = out.stdout;
    if bytes.len() > 44 && &bytes[..4] == b"RIFF" {
        let n = bytes.len() as u32;
        bytes[4..8].copy_from_slice(&(n - 8).to_le_bytes());
        bytes[40..44].copy_from_slice(&(n - 44).to_le_bytes());
    }
    let audio = read_wav(std::io::Cursor::new(bytes), "espeak-ng output").map_err(bad_input)?;
    let loud = |x: &f32| x.abs() > 0.003;
    let first = audio.samples.iter().position(loud).unwrap_or(0);
    let last = audio.samples.iter().rposition(loud).unwrap_or(first);
    Ok(Audio {
        rate: audio.rate,
        samples: audio.samples[first..=last].to_vec(),
    })
}

/// The test sentences spoken word by word in one voice: the audio at the
/// recogniser's rate and each word's times.
fn word_timed(voice: &str, rate: u32) -> Result<(Audio, Vec<TimedWord>), Failure> {
    let sample_rate = headmotion::phones::frontend::RATE;
    let gap = |s: f64| vec![0f32; (s * sample_rate as f64) as usize];
    let mut samples = gap(0.3);
    let mut words = Vec::new();
    for sentence in SENTENCES {
        for w in sentence.split_whitespace() {
            let audio = resample(&speak(w, voice, rate)?, sample_rate);
            let start = samples.len() as f64 / sample_rate as f64;
            samples.extend_from_slice(&audio.samples);
            words.push(TimedWord {
                word: w.to_string(),
                start,
                end: samples.len() as f64 / sample_rate as f64,
            });
            samples.extend(gap(0.04));
        }
        samples.extend(gap(0.3));
    }
    Ok((
        Audio {
            rate: sample_rate,
            samples,
        },
        words,
    ))
}

/// Onset counts, and the phone error rate against the dictionary.
struct Scored {
    onsets: OnsetCounts,
    per: f64,
    aligned: bool,
}

fn synthetic(rec: &Recogniser) -> Result<(), Failure> {
    let text = SENTENCES.join(". ");
    let transcript = Transcript::parse(&text, "test sentences").map_err(bad_input)?;
    let dict = rec.dictionary();
    let pronounce = |w: &str| dict.phones(w).0;
    // [variant][with transcript]: summed over the voices.
    let mut totals = vec![[OnsetCounts::default(); 2]; variants().len()];
    let mut pers = vec![[0.0f64; 2]; variants().len()];
    println!("\n| espeak-ng voice | words/min | recogniser | p/b/m word onsets closed, no transcript % | lips shut in words without p/b/m % | PER % vs dictionary | onsets closed with transcript % |");
    println!("|---|---|---|---|---|---|---|");
    for (voice, rate) in VOICES {
        let (audio, words) = word_timed(voice, rate)?;
        let prosody = headmotion::prosody::analyse_speech(&audio, &Default::default());
        let reference: Vec<PhoneSegment> = words
            .iter()
            .flat_map(|w| pronounce(&w.word))
            .map(|p| PhoneSegment::new(p, 0.0, 0.0))
            .collect();
        let unfloored = cepstra_without_floor(&audio.samples);
        for (v, (label, floor, params)) in variants().into_iter().enumerate() {
            let cepstra = if floor { &prosody.cepstra } else { &unfloored };
            let emissions = rec.emissions(cepstra, &params);
            let scored = [None, Some(&transcript)].map(|t| {
                let r = rec.recognise_emissions(&emissions, t, &params);
                let shut = shut_with(&prosody, &r.segments);
                Scored {
                    onsets: onset_counts(&words, pronounce, &shut, prosody.frame_rate),
                    per: phone_error_rate(&r.segments, &reference),
                    aligned: r.aligned,
                }
            });
            println!(
                "| {voice} | {rate} | {label} | {:.1} ({}/{}) | {:.1} | {:.1} | {:.1}{} |",
                scored[0].onsets.onset_pct(),
                scored[0].onsets.onsets_closed,
                scored[0].onsets.onsets,
                scored[0].onsets.shut_pct(),
                scored[0].per,
                scored[1].onsets.onset_pct(),
                if scored[1].aligned {
                    ""
                } else {
                    " (did not align)"
                },
            );
            for (k, s) in scored.iter().enumerate() {
                totals[v][k].add(&s.onsets);
                pers[v][k] += s.per / VOICES.len() as f64;
            }
        }
    }
    println!("\n| espeak-ng word-timed speech, all voices | p/b/m word onsets closed % | lips shut in words without p/b/m % | PER % vs dictionary (mean over voices) |");
    println!("|---|---|---|---|");
    for (v, (label, _, _)) in variants().into_iter().enumerate() {
        for (k, mode) in ["no transcript", "with transcript"].into_iter().enumerate() {
            let c = &totals[v][k];
            // Today's rows carry the plain labels the tests look for.
            let name = if label == "today" {
                mode.to_string()
            } else {
                format!("{mode}, recogniser {label}")
            };
            println!(
                "| {name} | {:.1} ({}/{}) | {:.1} | {:.1} |",
                c.onset_pct(),
                c.onsets_closed,
                c.onsets,
                c.shut_pct(),
                pers[v][k]
            );
        }
    }
    Ok(())
}
