//! Lexical stress of the real takes, for the nods-on-stress score: a
//! take's transcript (words recognised offline by `scripts/transcribe.py`:
//! the corpus has none of its own) aligned to its audio by the same
//! forced alignment `synth --text` uses (words the dictionary lacks
//! pronounced by its spelling rules, without stress), giving vowels with
//! the dictionary's stress. A transcript that does not fit the audio (the
//! aligner's own test, as for `synth --text`) gives no vowels: the take then
//! has no stress score.

use crate::corpus::Take;
use crate::model::nods::Vowel;
use crate::phones::{DecodeParams, PhoneError, Recogniser, Transcript};

/// What aligning one take's transcript gave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TakeStress {
    /// `source/name`, as in the take scores.
    pub name: String,
    pub words: usize,
    /// Whether the transcript fitted the audio.
    pub aligned: bool,
    /// Its vowels with their stress, seconds from the take's start (empty
    /// when it did not fit).
    pub vowels: Vec<Vowel>,
    /// Words the dictionary lacks (pronounced by spelling rules).
    pub unknown: Vec<String>,
}

impl TakeStress {
    /// How many of the vowels carry primary stress.
    pub fn primary(&self) -> usize {
        self.vowels.iter().filter(|v| v.stress == Some(1)).count()
    }
}

/// What can stop an alignment.
#[derive(Debug, thiserror::Error)]
pub enum StressError {
    #[error(transparent)]
    Audio(#[from] crate::audio::AudioError),
    #[error(transparent)]
    Phones(#[from] PhoneError),
}

/// `transcript` aligned to `take`'s whole recording (the transcript is of
/// the whole file; vowels past the motion's end find no frames later).
pub fn align_take(take: &Take, transcript: &Transcript) -> Result<TakeStress, StressError> {
    let recogniser = Recogniser::bundled()?;
    let params = DecodeParams::default();
    // Corpus prosody is analysed without the recogniser's cepstra.
    let audio = crate::audio::read_audio_file(&take.audio_path)?;
    let audio = crate::audio::resample(&audio, crate::phones::frontend::RATE);
    let cepstra = crate::phones::frontend::cepstra(&audio.samples);
    let emissions = recogniser.emissions(&cepstra, &params);
    let recognition = recogniser.recognise_emissions(&emissions, Some(transcript), &params);
    let (_, unknown) = crate::phones::align::units(recogniser, &transcript.words);
    let vowels = if recognition.aligned {
        recognition
            .segments
            .iter()
            .filter(|s| s.phone.is_vowel())
            .map(|s| Vowel {
                start: s.start,
                end: s.end,
                stress: s.stress,
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok(TakeStress {
        name: format!("{}/{}", take.source, take.name),
        words: transcript.words.len(),
        aligned: recognition.aligned,
        vowels,
        unknown,
    })
}
