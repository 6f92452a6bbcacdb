//! The evaluation report: an [`Evaluation`] as Markdown, every score with
//! its baselines and the settings it was measured with.

use super::protocol::summarise;
use super::{EvalSettings, Evaluation};
use std::fmt::Write as _;

fn f2((m, s): (f64, f64)) -> String {
    format!("{m:.2} ± {s:.2}")
}

/// The report's Markdown; `seconds` is how long the evaluation took.
pub fn markdown(e: &Evaluation, settings: &EvalSettings, seconds: f64) -> String {
    let mut md = String::new();
    let cv = settings.cross_validation.label();
    corpus_and_settings(&mut md, e, settings);
    paper_protocol(&mut md, e);
    leave_one_take_out(&mut md, e, &cv);
    naturalness_table(&mut md, e, &cv);
    gesture_tables(&mut md, e);
    stress_tables(&mut md, e);
    leave_one_source_out(&mut md, e, &cv);
    mouth_table(&mut md, e);
    let _ = writeln!(md, "\nEvaluation took {seconds:.1} s.");
    md
}

/// The title, the corpus and the synthesis settings, and the data's own prosody–pose CCA.
fn corpus_and_settings(md: &mut String, e: &Evaluation, settings: &EvalSettings) {
    let d = &settings.synthesis;
    let _ = writeln!(md, "# headmotion evaluation\n");
    let _ = writeln!(
        md,
        "Corpus: {} takes, {} utterances, {:.1} s. Synthesis: method {}, key poses {}/s, noise ±{}° (the paper's method only), grammar weight {}, insertion penalty {}, seed {}.\n",
        e.takes,
        e.utterances,
        e.seconds,
        d.method.name(),
        d.keyframe_rate,
        d.noise_deg,
        d.grammar_weight,
        d.insertion_penalty,
        settings.seed
    );
    let _ = writeln!(
        md,
        "## Prosody–pose CCA of the data\n\nPer utterance, 6-D prosody vs 3-D pose: {} (the paper reports r ≈ 0.7 on its data).\n",
        f2(e.data_cca)
    );
}

/// The paper's 80/20 protocol: one row per configuration, beside its baselines.
fn paper_protocol(md: &mut String, e: &Evaluation) {
    let _ = writeln!(
        md,
        "## The paper's protocol (80/20 by utterance)\n\n{} training and {} test utterances. D̄: Euclidean distance between original and synthesized Euler angles, degrees, mean ± std over frames. CCA: first canonical correlation per test utterance, mean ± std. Baselines on the same test utterances: the model driven by another test utterance's audio (mismatched), a path drawn from the bigram alone, and the training mean pose.\n",
        e.train_utterances, e.test_utterances
    );
    let _ = writeln!(
        md,
        "| config | D̄ | CCA | D̄ mismatched | CCA mismatched | D̄ bigram alone | CCA bigram alone | D̄ mean pose | train s |\n|---|---|---|---|---|---|---|---|---|"
    );
    for row in &e.paper {
        match &row.scores {
            Err(err) => {
                let _ = writeln!(md, "| {} | cannot train: {err} |||||||", row.config.label());
            }
            Ok(s) => {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
                    row.config.label(),
                    f2(s.d),
                    f2(s.cca),
                    f2(s.d_mismatched),
                    f2(s.cca_mismatched),
                    f2(s.d_bigram),
                    f2(s.cca_bigram),
                    f2(s.d_mean_pose),
                    row.train_seconds
                );
            }
        }
    }
}

/// Leave one take out: per take for the chosen method, then the means per method.
fn leave_one_take_out(md: &mut String, e: &Evaluation, cv: &str) {
    let chosen = &e.methods[0];
    let _ = writeln!(
        md,
        "\n## Leave one take out ({cv})\n\nEach take synthesized from its own audio by a model trained on the other takes (its motion library too: a take never supplies its own motion). Coupling: Pearson r between 25 ms energy (dB) and head angular speed, both smoothed over 200 ms; the mismatched track is made from the next take's audio and scored against this take's speech. Spread: RMS over axes of each angle's std. Plots: `loto-TAKE.png` (blue original, orange synthesized; pitch, yaw, roll). Per take, with {}:\n",
        chosen.label
    );
    let _ = writeln!(
        md,
        "| take | D̄ ° | CCA | CCA mismatched | coupling real | coupling synth | coupling mismatched | spread real ° | spread synth ° | speed real °/s | speed synth °/s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for t in &chosen.takes {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.1} | {:.1} |",
            t.name, t.d, t.cca, t.cca_mismatched, t.coupling_real, t.coupling_synth, t.coupling_mismatched,
            t.spread_real, t.spread_synth, t.speed_real, t.speed_synth
        );
    }
    let _ = writeln!(
        md,
        "\nMeans over takes, per method:\n\n| method | D̄ ° | CCA | CCA mismatched | coupling real / synth / mismatched | spread ratio | speed ratio |\n|---|---|---|---|---|---|---|"
    );
    for m in &e.methods {
        let s = summarise(&m.takes);
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.3} | {:.3} / {:.3} / {:.3} | {:.2} | {:.2} |",
            m.label,
            s.d,
            s.cca,
            s.cca_mismatched,
            s.coupling_real,
            s.coupling_synth,
            s.coupling_mismatched,
            s.spread_ratio,
            s.speed_ratio
        );
    }
}

/// Whether a classifier tells the synthesized motion from real motion, per method.
fn naturalness_table(md: &mut String, e: &Evaluation, cv: &str) {
    let _ = writeln!(
        md,
        "\n### Does it pass for real? ({cv}, leave one take out)\n\nA logistic regression on 2 s windows (1 s apart) of head motion — per-axis spread and range, speed mean, spread and 90th percentile, acceleration per unit speed, the share of motion below 1 Hz, speed–energy correlation — trained to tell real from candidate windows on all other takes and tested on the held-out take. Balanced accuracy: 50 % means indistinguishable. For scale: the real motion played backwards {:.1} %, another take's real motion {:.1} %. Ratios are medians over takes of synthesized / real; balance is (synthesized pitch/roll spread) / (real pitch/roll spread).\n\n| method | real vs synthesized | real vs mismatched audio | spread ratio pitch / yaw / roll | pitch/roll balance | speed ratio |\n|---|---|---|---|---|---|",
        100.0 * e.real_baselines.reversed,
        100.0 * e.real_baselines.other_real,
    );
    for m in &e.methods {
        let n = &m.naturalness;
        let _ = writeln!(
            md,
            "| {} | {:.1} % | {:.1} % | {:.2} / {:.2} / {:.2} | {:.2} | {:.2} |",
            m.label,
            100.0 * n.synthesized,
            100.0 * n.mismatched,
            n.spread_ratio[0],
            n.spread_ratio[1],
            n.spread_ratio[2],
            n.pitch_roll_balance,
            n.speed_ratio
        );
    }
}

/// Leave one source out: the means per held-out source.
fn leave_one_source_out(md: &mut String, e: &Evaluation, cv: &str) {
    let _ = writeln!(md, "\n## Leave one source out ({cv})\n");
    let _ = writeln!(
        md,
        "| held-out source | takes | D̄ ° | CCA | CCA mismatched | coupling real | coupling synth | coupling mismatched | spread ratio | speed ratio |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for (source, scores) in &e.leave_one_source_out {
        let s = summarise(scores);
        let _ = writeln!(
            md,
            "| {source} | {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} |",
            scores.len(),
            s.d,
            s.cca,
            s.cca_mismatched,
            s.coupling_real,
            s.coupling_synth,
            s.coupling_mismatched,
            s.spread_ratio,
            s.speed_ratio
        );
    }
}

/// The mouth from audio against the captured mouth curves, per take and curve.
fn mouth_table(md: &mut String, e: &Evaluation) {
    let _ = writeln!(
        md,
        "\n## The mouth from audio vs captured mouths\n\nPearson r per take and curve between the lip sync's weight (phones recognised in the audio alone, no transcript) and the captured curve (BEAT2: jaw-joint rotation about X; Live Link Face: ARKit curves; `MouthSmile` = mean of left and right), at lag 0 and at the best lag within ±100 ms (positive: the capture follows), beside the older loudness-driven mouth and the loudness (dB) itself.\n\n| take | curve | predicted by | r | best r (lag ms) | loudness mouth r | loudness r |\n|---|---|---|---|---|---|---|"
    );
    for m in &e.mouth {
        let _ = writeln!(
            md,
            "| {} | {} | `{}` | {:.3} | {:.3} ({:+.0}) | {:.3} | {:.3} |",
            m.take,
            m.curve,
            m.predicted_by,
            m.r,
            m.r_best,
            m.lag_ms,
            m.r_loudness_mouth,
            m.r_energy
        );
    }
}

/// Nods, pauses, smoothness and spread per method and capture type.
fn gesture_tables(md: &mut String, e: &Evaluation) {
    let opt =
        |v: Option<f64>, scale: f64| v.map_or("–".to_string(), |x| format!("{:.2}", x * scale));
    let _ = writeln!(
        md,
        "\n### Nods, pauses, smoothness (leave one take out)\n\nMedians over takes, real / synthesized. Nods: down-up pitch swings of at least {:.1}° a side, 0.1–0.8 s, found between turning points of the pitch. On accent: share of nod peaks within ±{:.0} ms of a prosodic accent (an energy peak with F0 above the utterance mean or rising into it; phone stress is not used here), beside the share of speech time that near one (chance). Pause/speech: mean angular speed in unvoiced stretches of at least {:.1} s over that elsewhere. Above 3 Hz: RMS of the angles high-passed at 3 Hz (zero-phase Butterworth), degrees. Spread: per-axis standard deviation, degrees.\n\n| method | takes | nods/min | on accent (chance) | pause/speech speed | above 3 Hz ° | spread pitch / yaw / roll ° |\n|---|---|---|---|---|---|---|",
        crate::model::nods::MIN_NOD_DEG,
        1000.0 * super::gestures::ON_ACCENT_S,
        super::gestures::PAUSE_S,
    );
    for m in &e.methods {
        for g in &m.gestures {
            let who = match g.capture {
                None => m.label.clone(),
                Some(c) => format!("{}, {} capture", m.label, c.name()),
            };
            let (r, s) = (&g.real, &g.synthesized);
            let _ = writeln!(
                md,
                "| {who} | {} | {:.1} / {:.1} | {} / {} ({:.2}) | {} / {} | {:.3} / {:.3} | {:.2} / {:.2} / {:.2} vs {:.2} / {:.2} / {:.2} |",
                g.takes,
                r.nods_per_minute,
                s.nods_per_minute,
                opt(r.nods_on_accent, 1.0),
                opt(s.nods_on_accent, 1.0),
                g.chance_on_accent,
                opt(r.pause_speed_ratio, 1.0),
                opt(s.pause_speed_ratio, 1.0),
                r.high_pass_rms_deg,
                s.high_pass_rms_deg,
                r.spread[0],
                r.spread[1],
                r.spread[2],
                s.spread[0],
                s.spread[1],
                s.spread[2],
            );
        }
    }
}

/// Nods on primary-stressed vowels of the recognised transcripts, per
/// method and capture type, and what each take's transcript gave (only
/// with `--transcripts`).
fn stress_tables(md: &mut String, e: &Evaluation) {
    if e.stress.is_empty() {
        return;
    }
    let fitted = e.stress.iter().filter(|s| s.aligned).count();
    let _ = writeln!(
        md,
        "\n### Nods on stressed vowels (leave one take out, transcripts given)\n\nThe words of {} takes' transcripts ({fitted} fitted their audio) aligned to the audio by the aligner `synth --text` uses, words the dictionary lacks pronounced by its spelling rules (no stress for them). When the transcripts are recognised by speech recognition (`scripts/transcribe.py`: CMU Sphinx US English), their word error rate is unknown: no reference transcripts exist for these takes. On stress: nod peaks within ±{:.0} ms of the centre of a primary-stressed vowel (CMU stress 1, function words included), pooled over the takes with a fitted transcript (on / nods), with a one-sided binomial p against chance (nods taken as independent); chance: the share of speech frames (outside unvoiced stretches of at least {:.1} s) that near one, and of all frames (nods fall in pauses too); the p is against the first. Synthesized: from the audio alone (nods on prosodic accents, no phones), as above; with transcript: the same model given the aligned vowels and their stress, as `synth --text` does (the paper's method has no nod layer, so there it changes nothing); mismatched: the model driven by the next take's audio, scored against this take's vowels.\n\n| method | takes | real | synthesized | with transcript | mismatched | chance: speech / all frames |\n|---|---|---|---|---|---|---|",
        e.stress.len(),
        1000.0 * super::gestures::ON_ACCENT_S,
        super::gestures::PAUSE_S,
    );
    for m in &e.methods {
        for g in &m.gestures {
            let Some(s) = &g.stress else { continue };
            let who = match g.capture {
                None => m.label.clone(),
                Some(c) => format!("{}, {} capture", m.label, c.name()),
            };
            let chance = s.chance();
            let cell = |n: &super::gestures::NodsNear| match n.share() {
                None => "– (0 nods)".to_string(),
                Some(x) => format!("{x:.2} ({}/{}, p {:.2})", n.on, n.nods, n.p_above(chance)),
            };
            let _ = writeln!(
                md,
                "| {who} | {} | {} | {} | {} | {} | {chance:.2} / {:.2} |",
                s.takes,
                cell(&s.real),
                cell(&s.synthesized),
                cell(&s.with_transcript),
                cell(&s.mismatched),
                s.chance_all_frames(),
            );
        }
    }
    let _ = writeln!(
        md,
        "\nPer take: what its transcript gave, and the real motion's nods on its primary-stressed vowels:\n\n| take | words | fits the audio | vowels (primary-stressed) | words not in the dictionary | real nods on stress | chance |\n|---|---|---|---|---|---|---|"
    );
    let rate = crate::prosody::FRAME_RATE;
    for s in &e.stress {
        let scores = e.methods[0].takes.iter().find(|t| t.name == s.name);
        let (on, chance) = match scores.filter(|_| s.aligned) {
            Some(t) => {
                let (on, nods) = super::gestures::nods_near(&t.real, &t.stressed, rate);
                let (near, speech) = super::gestures::speech_near(&t.f0_hz, &t.stressed, rate);
                (
                    format!("{on}/{nods}"),
                    format!("{:.2}", near as f64 / speech.max(1) as f64),
                )
            }
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} ({}) | {} | {on} | {chance} |",
            s.name,
            s.words,
            if s.aligned { "yes" } else { "no" },
            s.vowels.len(),
            s.primary(),
            s.unknown.len(),
        );
    }
}
