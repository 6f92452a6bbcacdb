//! `headmotion lipsync-eval`: lip sync scored on speech whose words are
//! known. On a folder of recordings with transcripts (X.wav with X.txt, or
//! one `--text` for all): the phones heard against the transcript aligned
//! (phone error rate), and whether the lips close inside the aligned p, b,
//! m phones and stay open in vowels, without and with the transcript. With
//! `--espeak`: word-timed synthetic speech (each word spoken alone by
//! espeak-ng, joined with 40 ms gaps, so every onset is known) scored on
//! lips shut within −60..+30 ms of each p/b/m word onset and on lips shut
//! inside words without p/b/m. Also the mouth stage's speed.

use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::audio::{read_wav, resample, Audio};
use headmotion::eval::lipsync::{
    closure_counts, lips_shut, onset_counts, phone_error_rate, ClosureCounts, OnsetCounts,
    TimedWord,
};
use headmotion::face::animate::{animate, FaceParams};
use headmotion::face::mouth::MouthDriver;
use headmotion::phones::{DecodeParams, Phone, Recogniser, Transcript};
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
fn shut_with(prosody: &Prosody, phones: &[headmotion::phones::PhoneSegment]) -> Vec<bool> {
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
        let emissions = rec.emissions(&prosody.cepstra);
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
        let with = closure_counts(
            reference,
            &shut_with(&prosody, reference),
            prosody.frame_rate,
        );
        let count = reference.iter().filter(|p| p.phone != Phone::Sil).count();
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
    Ok(())
}

/// One word spoken by espeak-ng, silence trimmed.
fn speak(word: &str) -> Result<Audio, Failure> {
    let out = std::process::Command::new("espeak-ng")
        .args(["--stdout", word])
        .output()
        .map_err(|e| bad(format!("espeak-ng: cannot run it ({e}); install espeak-ng")))?;
    if !out.status.success() {
        return Err(bad(format!("espeak-ng failed on {word:?}")));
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

fn synthetic(rec: &Recogniser) -> Result<(), Failure> {
    let rate = 16_000u32;
    let gap = |s: f64| vec![0f32; (s * rate as f64) as usize];
    let mut samples = gap(0.3);
    let mut words = Vec::new();
    for sentence in SENTENCES {
        for w in sentence.split_whitespace() {
            let audio = resample(&speak(w)?, rate);
            let start = samples.len() as f64 / rate as f64;
            samples.extend_from_slice(&audio.samples);
            words.push(TimedWord {
                word: w.to_string(),
                start,
                end: samples.len() as f64 / rate as f64,
            });
            samples.extend(gap(0.04));
        }
        samples.extend(gap(0.3));
    }
    let audio = Audio { rate, samples };
    let prosody = headmotion::prosody::analyse_speech(&audio, &Default::default());
    let text = SENTENCES.join(". ");
    let transcript = Transcript::parse(&text, "test sentences").map_err(bad_input)?;
    let params = DecodeParams::default();
    let emissions = rec.emissions(&prosody.cepstra);
    let dict = rec.dictionary();
    let pronounce = |w: &str| dict.phones(w).0;
    let reference: Vec<headmotion::phones::PhoneSegment> = words
        .iter()
        .flat_map(|w| pronounce(&w.word))
        .map(|p| headmotion::phones::PhoneSegment::new(p, 0.0, 0.0))
        .collect();
    println!("\n| espeak-ng word-timed speech | p/b/m word onsets closed % | lips shut in words without p/b/m % | PER % vs dictionary |");
    println!("|---|---|---|---|");
    for (label, t) in [
        ("no transcript", None),
        ("with transcript", Some(&transcript)),
    ] {
        let r = rec.recognise_emissions(&emissions, t, &params);
        let shut = shut_with(&prosody, &r.segments);
        let mut c = OnsetCounts::default();
        c.add(&onset_counts(&words, pronounce, &shut, prosody.frame_rate));
        println!(
            "| {label}{} | {:.1} ({}/{}) | {:.1} | {:.1} |",
            if t.is_some() && !r.aligned {
                " (did not align)"
            } else {
                ""
            },
            c.onset_pct(),
            c.onsets_closed,
            c.onsets,
            c.shut_pct(),
            phone_error_rate(&r.segments, &reference)
        );
    }
    Ok(())
}
