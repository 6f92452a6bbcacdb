//! Forced alignment: the phones of a known transcript laid along the audio
//! by Viterbi search through their chain of HMMs. A pause (silence) may
//! come before the first word, between any two words and after the last;
//! each is optional. States far below the best at a frame are pruned (a
//! beam), so memory follows the few units alive at each frame rather than
//! the whole transcript times the whole recording.

use super::model::{PhoneModel, STATES};
use super::Recogniser;

/// Pruning beam, log-likelihood below the frame's best.
const BEAM: f64 = 1500.0;

/// One phone of the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub phone: usize,
    /// An optional pause may be skipped.
    pub optional: bool,
    /// The lexical stress of a vowel, from the dictionary (CMU digits: 0
    /// none, 1 primary, 2 secondary); `None` for consonants, pauses and
    /// words without a stress entry.
    pub stress: Option<u8>,
}

/// The chain for `words`: pause, word, pause, word, …, pause; and the
/// words the dictionary lacked (pronounced by the letter rules), in order
/// of first appearance.
pub fn units(rec: &Recogniser, words: &[String]) -> (Vec<Unit>, Vec<String>) {
    let model = &rec.model;
    let dict = rec.dictionary();
    let pause = Unit {
        phone: model.silence,
        optional: true,
        stress: None,
    };
    let mut out = vec![pause];
    let mut unknown: Vec<String> = Vec::new();
    for w in words {
        let (phones, known) = dict.phones(w);
        if !known && !unknown.contains(w) {
            unknown.push(w.clone());
        }
        // The stress digits go to the word's vowels in order.
        let mut digits = dict.stress(w).unwrap_or(&[]).iter().copied();
        let word: Vec<Unit> = phones
            .iter()
            .filter_map(|p| {
                let stress = if p.is_vowel() { digits.next() } else { None };
                model.index(p.name()).map(|phone| Unit {
                    phone,
                    optional: false,
                    stress,
                })
            })
            .collect();
        if word.is_empty() {
            continue;
        }
        out.extend(word);
        out.push(pause);
    }
    (out, unknown)
}

/// The unit at each frame and the path's log-score, or `None` when no path
/// through every required unit survives (audio too short for the
/// transcript, or pruned away).
pub fn align(
    model: &PhoneModel,
    units: &[Unit],
    emissions: &[Vec<f32>],
) -> Option<(Vec<usize>, f64)> {
    let (u_count, t_count) = (units.len(), emissions.len());
    if u_count == 0 || t_count == 0 {
        return None;
    }
    let n = u_count * STATES;
    let lt = |u: usize| &model.phones[units[u].phone].log_trans;
    let em = |t: usize, st: usize| {
        let (u, s) = (st / STATES, st % STATES);
        emissions[t][units[u].phone * STATES + s] as f64
    };
    // Units a path may enter first: the first, and past leading optional
    // ones.
    let mut delta = vec![f64::NEG_INFINITY; n];
    let mut next = vec![f64::NEG_INFINITY; n];
    let mut hi = 0;
    for u in 0..u_count {
        delta[u * STATES] = em(0, u * STATES);
        hi = u * STATES;
        if !units[u].optional {
            break;
        }
    }
    let mut lo = 0;
    // Per frame: the first state of its stored range and, per state, where
    // it came from: 0..3 the same unit's state i, 3..6 the previous unit's
    // state i, 6..9 the unit before that (across a skipped pause).
    let mut rows: Vec<(usize, Vec<u8>)> = Vec::with_capacity(t_count);
    rows.push((0, Vec::new()));
    // Where each buffer may hold finite scores (the rest is −∞).
    let mut delta_range = (0usize, hi);
    let mut next_range = (0usize, 0usize);
    for t in 1..t_count {
        let a = lo;
        let b = (n - 1).min((hi / STATES + 2) * STATES + STATES - 1);
        for v in &mut next[next_range.0..=next_range.1] {
            *v = f64::NEG_INFINITY;
        }
        let mut codes = vec![0u8; b - a + 1];
        let mut best_frame = f64::NEG_INFINITY;
        for st in a..=b {
            let (u, j) = (st / STATES, st % STATES);
            let mut best = (f64::NEG_INFINITY, 0u8);
            for i in j.saturating_sub(2)..=j {
                let v = delta[u * STATES + i] + lt(u)[i][j] as f64;
                if v > best.0 {
                    best = (v, i as u8);
                }
            }
            if j == 0 {
                let mut from = |prev: usize, base: u8| {
                    for i in 0..STATES {
                        let v = delta[prev * STATES + i] + lt(prev)[i][STATES] as f64;
                        if v > best.0 {
                            best = (v, base + i as u8);
                        }
                    }
                };
                if u >= 1 {
                    from(u - 1, 3);
                }
                if u >= 2 && units[u - 1].optional {
                    from(u - 2, 6);
                }
            }
            if best.0 > f64::NEG_INFINITY {
                let v = best.0 + em(t, st);
                next[st] = v;
                best_frame = best_frame.max(v);
            }
            codes[st - a] = best.1;
        }
        if best_frame == f64::NEG_INFINITY {
            return None;
        }
        // Prune: keep the range of states within the beam.
        let floor = best_frame - BEAM;
        // The best state is within the beam, so both ends exist.
        let new_lo = (a..=b).find(|&s| next[s] >= floor).unwrap_or(a);
        let new_hi = (a..=b).rev().find(|&s| next[s] >= floor).unwrap_or(b);
        for s in a..new_lo {
            next[s] = f64::NEG_INFINITY;
        }
        for s in new_hi + 1..=b {
            next[s] = f64::NEG_INFINITY;
        }
        lo = new_lo;
        hi = new_hi;
        rows.push((a, codes));
        std::mem::swap(&mut delta, &mut next);
        next_range = delta_range;
        delta_range = (a, b);
    }
    // The path must leave the last unit (or the last required one).
    let mut end = (f64::NEG_INFINITY, 0usize);
    for u in (0..u_count).rev() {
        for i in 0..STATES {
            let v = delta[u * STATES + i] + lt(u)[i][STATES] as f64;
            if v > end.0 {
                end = (v, u * STATES + i);
            }
        }
        if !units[u].optional {
            break;
        }
    }
    if end.0 == f64::NEG_INFINITY {
        return None;
    }
    let mut st = end.1;
    let mut frames = vec![0usize; t_count];
    for t in (0..t_count).rev() {
        frames[t] = st / STATES;
        if t == 0 {
            break;
        }
        let (a, codes) = &rows[t];
        let code = codes[st - a] as usize;
        let u = st / STATES;
        st = match code {
            0..=2 => u * STATES + code,
            3..=5 => (u - 1) * STATES + code - 3,
            _ => (u - 2) * STATES + code - 6,
        };
    }
    Some((frames, end.0))
}
