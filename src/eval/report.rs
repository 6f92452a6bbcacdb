//! The evaluation report: an [`Evaluation`] as Markdown, every score with
//! its baselines and the settings it was measured with.

use super::protocol::{summarise, CvSummary};
use super::{EvalSettings, Evaluation};
use std::fmt::Write as _;

fn f2((m, s): (f64, f64)) -> String {
    format!("{m:.2} ± {s:.2}")
}

/// The report's Markdown; `seconds` is how long the evaluation took.
pub fn markdown(e: &Evaluation, settings: &EvalSettings, seconds: f64) -> String {
    let d = &settings.synthesis;
    let mut md = String::new();
    let _ = writeln!(md, "# headmotion evaluation\n");
    let _ = writeln!(
        md,
        "Corpus: {} takes, {} utterances, {:.1} s. Synthesis: key poses {}/s, noise ±{}°, grammar weight {}, insertion penalty {}, seed {}.\n",
        e.takes,
        e.utterances,
        e.seconds,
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
    let cv = settings.cross_validation.label();
    let _ = writeln!(
        md,
        "\n## Leave one take out ({cv})\n\nEach take synthesized from its own audio by a model trained on the other takes. Coupling: Pearson r between 25 ms energy (dB) and head angular speed, both smoothed over 200 ms; the mismatched track is made from the next take's audio and scored against this take's speech. Spread: RMS over axes of each angle's std. Plots: `loto-TAKE.png` (blue original, orange synthesized; pitch, yaw, roll).\n"
    );
    let _ = writeln!(
        md,
        "| take | D̄ ° | CCA | CCA mismatched | coupling real | coupling synth | coupling mismatched | spread real ° | spread synth ° | speed real °/s | speed synth °/s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for t in &e.leave_one_take_out {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.1} | {:.1} |",
            t.name, t.d, t.cca, t.cca_mismatched, t.coupling_real, t.coupling_synth, t.coupling_mismatched,
            t.spread_real, t.spread_synth, t.speed_real, t.speed_synth
        );
    }
    write_summary(
        &mut md,
        "mean over takes",
        &summarise(&e.leave_one_take_out),
    );
    let n = &e.naturalness;
    let _ = writeln!(
        md,
        "\n### Does it pass for real? ({cv}, leave one take out)\n\nA logistic regression on 2 s windows (1 s apart) of head motion — per-axis spread and range, speed mean, spread and 90th percentile, acceleration per unit speed, the share of motion below 1 Hz, speed–energy correlation — trained to tell real from candidate windows on all other takes and tested on the held-out take. Balanced accuracy: 50 % means indistinguishable.\n\n| candidate | balanced accuracy |\n|---|---|\n| synthesized from the take's own audio | {:.1} % |\n| synthesized from another take's audio | {:.1} % |\n| the real motion played backwards | {:.1} % |\n\nSpread ratio synthesized / real, median over takes: pitch {:.2}, yaw {:.2}, roll {:.2}; pitch/roll balance (synthesized pitch/roll over real pitch/roll) {:.2}.",
        100.0 * n.synthesized,
        100.0 * n.mismatched,
        100.0 * n.reversed,
        n.spread_ratio[0],
        n.spread_ratio[1],
        n.spread_ratio[2],
        n.pitch_roll_balance
    );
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
    let _ = writeln!(
        md,
        "\n## Mouth opening from audio vs the real jaw\n\nPearson r per take between the predicted jaw drop (`AU26_JawDrop` weight from the audio alone) and the captured opening (BEAT2: jaw-joint rotation about X, degrees; Live Link Face: ARKit `JawOpen`), raw and both smoothed over 100 ms.\n\n| take | r | r smoothed |\n|---|---|---|"
    );
    for (take, r, rs) in &e.mouth {
        let _ = writeln!(md, "| {take} | {r:.3} | {rs:.3} |");
    }
    let _ = writeln!(md, "\nEvaluation took {seconds:.1} s.");
    md
}

fn write_summary(md: &mut String, label: &str, s: &CvSummary) {
    let _ = writeln!(
        md,
        "\n**{label}**: D̄ {:.2}°, CCA {:.3} vs mismatched {:.3} (gain {:+.3}); coupling real {:.3}, synthesized {:.3}, mismatched {:.3}; spread ratio synth/real {:.2}; angular speed ratio {:.2}.",
        s.d,
        s.cca,
        s.cca_mismatched,
        s.cca - s.cca_mismatched,
        s.coupling_real,
        s.coupling_synth,
        s.coupling_mismatched,
        s.spread_ratio,
        s.speed_ratio
    );
}
