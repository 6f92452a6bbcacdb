//! Expressions on cue: constant weight offsets (`--weights`) and named
//! expressions over time spans (`--expression smile:0.8@2-5`), layered on
//! top of the face animated from speech. Sits after [`super::animate`] in
//! the performance ([`crate::perform`]), so it applies to synthesized faces
//! and to faces read from a track alike.
//!
//! The named expressions are FACS combinations (Ekman and Friesen's
//! prototypes, reduced to the shapes a talking face can hold while it
//! speaks): a smile is AU6 + AU12 (the cheek raise is what tells a felt
//! smile from a polite one, Duchenne's marker), a frown AU4 + AU15 + AU17,
//! surprise AU1 + AU2 + AU5 + AU26, concern AU1 + AU4 + AU15. Each fades in
//! and out over [`RAMP_S`] with a smoothstep, inside its span.

use crate::shapes::Shape;
use crate::shapes::SHAPE_COUNT;

/// Fade in and out of an expression, seconds (shortened to half the span
/// when the span is shorter than two fades).
pub const RAMP_S: f64 = 0.3;

/// The named expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExpressionKind {
    Smile,
    Frown,
    Surprise,
    Concern,
}

impl ExpressionKind {
    pub const ALL: [ExpressionKind; 4] = [
        ExpressionKind::Smile,
        ExpressionKind::Frown,
        ExpressionKind::Surprise,
        ExpressionKind::Concern,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ExpressionKind::Smile => "smile",
            ExpressionKind::Frown => "frown",
            ExpressionKind::Surprise => "surprise",
            ExpressionKind::Concern => "concern",
        }
    }

    /// The shapes of the expression at full intensity (both sides).
    pub fn shapes(self) -> &'static [(Shape, f32)] {
        use Shape::*;
        match self {
            ExpressionKind::Smile => &[
                (CheekRaiserL, 0.7),
                (CheekRaiserR, 0.7),
                (LipCornerPullerL, 0.85),
                (LipCornerPullerR, 0.85),
                (LidTightenerL, 0.2),
                (LidTightenerR, 0.2),
            ],
            ExpressionKind::Frown => &[
                (BrowLowererL, 0.8),
                (BrowLowererR, 0.8),
                (LipCornerDepressorL, 0.6),
                (LipCornerDepressorR, 0.6),
                (ChinRaiser, 0.35),
                (LidTightenerL, 0.3),
                (LidTightenerR, 0.3),
            ],
            ExpressionKind::Surprise => &[
                (InnerBrowRaiserL, 0.85),
                (InnerBrowRaiserR, 0.85),
                (OuterBrowRaiserL, 0.8),
                (OuterBrowRaiserR, 0.8),
                (UpperLidRaiserL, 0.6),
                (UpperLidRaiserR, 0.6),
                (JawDrop, 0.25),
            ],
            ExpressionKind::Concern => &[
                (InnerBrowRaiserL, 0.7),
                (InnerBrowRaiserR, 0.7),
                (BrowLowererL, 0.45),
                (BrowLowererR, 0.45),
                (LipCornerDepressorL, 0.3),
                (LipCornerDepressorR, 0.3),
            ],
        }
    }
}

/// One cue: an expression at an intensity (0..=1), over a span of seconds
/// (`None`: the whole clip; an open end: to the end of the clip).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Expression {
    pub kind: ExpressionKind,
    pub intensity: f32,
    pub span: Option<(f64, Option<f64>)>,
}

impl Expression {
    /// Parses `NAME[:INTENSITY][@START-END]` (intensity 0..=1, default 1;
    /// times in seconds, END may be left out for "to the end").
    pub fn parse(s: &str) -> Result<Expression, String> {
        let names: Vec<&str> = ExpressionKind::ALL.iter().map(|k| k.name()).collect();
        let (head, span) = match s.split_once('@') {
            Some((h, sp)) => (h, Some(sp)),
            None => (s, None),
        };
        let (name, intensity) = match head.split_once(':') {
            Some((n, i)) => (n, Some(i)),
            None => (head, None),
        };
        let name = name.trim();
        let kind = ExpressionKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                format!(
                    "unknown expression `{name}`: expected one of {} (NAME[:INTENSITY][@START-END])",
                    names.join(", ")
                )
            })?;
        let intensity = match intensity {
            None => 1.0,
            Some(i) => i
                .trim()
                .parse::<f32>()
                .ok()
                .filter(|v| (0.0..=1.0).contains(v))
                .ok_or_else(|| format!("`{s}`: the intensity must be a number in 0..=1"))?,
        };
        let span = match span {
            None => None,
            Some(sp) => {
                let err = || format!("`{s}`: expected @START-END in seconds, e.g. @1.5-4");
                let (a, b) = sp.split_once('-').ok_or_else(err)?;
                let time = |x: &str| {
                    x.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && *v >= 0.0)
                };
                let start = time(a).ok_or_else(err)?;
                let end = if b.trim().is_empty() {
                    None
                } else {
                    Some(time(b).ok_or_else(err)?)
                };
                if end.is_some_and(|e| e <= start) {
                    return Err(format!("`{s}`: the span ends before it starts"));
                }
                Some((start, end))
            }
        };
        Ok(Expression {
            kind,
            intensity,
            span,
        })
    }

    /// How much of the expression shows at `t` (0..=intensity): it fades in
    /// after the start and out before the end; an open end holds to the
    /// clip's end, and no span holds from the first frame to the last.
    pub fn amount(&self, t: f64) -> f32 {
        let Some((start, end)) = self.span else {
            return self.intensity;
        };
        let ramp = end.map_or(RAMP_S, |e| RAMP_S.min((e - start) / 2.0));
        let smooth = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let fade_in = smooth((t - start) / ramp);
        let fade_out = end.map_or(1.0, |e| smooth((e - t) / ramp));
        (self.intensity as f64 * fade_in.min(fade_out)) as f32
    }
}

/// What the user layers on the face: constant offsets per canonical shape
/// and expression cues. Added to the speech's weights, clamped to 0..=1.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceLayers {
    pub offsets: Option<[f32; SHAPE_COUNT]>,
    pub expressions: Vec<Expression>,
}

impl FaceLayers {
    pub fn is_empty(&self) -> bool {
        self.offsets.is_none() && self.expressions.is_empty()
    }

    /// The layer's weights at `t` (offsets plus every expression), before
    /// they are added to the face.
    pub fn at(&self, t: f64) -> [f32; SHAPE_COUNT] {
        let mut w = self.offsets.unwrap_or([0.0; SHAPE_COUNT]);
        for e in &self.expressions {
            let a = e.amount(t);
            if a > 0.0 {
                for (shape, gain) in e.kind.shapes() {
                    w[*shape] += a * gain;
                }
            }
        }
        w
    }

    /// Adds the layers to `weights` sampled at `times`, clamping to 0..=1.
    /// Empty weights (a track without a face) get the layers alone.
    pub fn apply(&self, times: &[f64], weights: &mut Vec<[f32; SHAPE_COUNT]>) {
        if self.is_empty() {
            return;
        }
        if weights.is_empty() {
            weights.resize(times.len(), [0.0; SHAPE_COUNT]);
        }
        for (t, w) in times.iter().zip(weights.iter_mut()) {
            let layer = self.at(*t);
            for (v, add) in w.iter_mut().zip(layer) {
                *v = (*v + add).clamp(0.0, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cues_parse_with_and_without_intensity_and_span() {
        let e = Expression::parse("smile").unwrap();
        assert_eq!(
            (e.kind, e.intensity, e.span),
            (ExpressionKind::Smile, 1.0, None)
        );
        let e = Expression::parse("Frown:0.5@1.5-4").unwrap();
        assert_eq!(e.kind, ExpressionKind::Frown);
        assert_eq!(e.intensity, 0.5);
        assert_eq!(e.span, Some((1.5, Some(4.0))));
        let e = Expression::parse("surprise@2-").unwrap();
        assert_eq!(e.span, Some((2.0, None)));
        for bad in [
            "grin",
            "smile:2",
            "smile:-0.1",
            "smile:x",
            "smile@4-2",
            "smile@a-b",
            "smile@3",
            "smile@-1-2",
        ] {
            let err = Expression::parse(bad).unwrap_err();
            assert!(!err.is_empty(), "{bad}");
        }
        assert!(Expression::parse("grin").unwrap_err().contains("smile"));
    }

    #[test]
    fn an_expression_fades_in_holds_and_fades_out_inside_its_span() {
        let e = Expression::parse("concern:0.8@1-3").unwrap();
        assert_eq!(e.amount(0.5), 0.0);
        assert_eq!(e.amount(1.0), 0.0);
        let rising = e.amount(1.15);
        assert!(rising > 0.0 && rising < 0.8, "{rising}");
        assert!((e.amount(2.0) - 0.8).abs() < 1e-6);
        let falling = e.amount(2.85);
        assert!(falling > 0.0 && falling < 0.8, "{falling}");
        assert_eq!(e.amount(3.0), 0.0);
        assert_eq!(e.amount(5.0), 0.0);
        // A short span fades over half its length and still peaks.
        let short = Expression::parse("smile@1-1.2").unwrap();
        assert!((short.amount(1.1) - 1.0).abs() < 1e-6);
        // An open end holds.
        let open = Expression::parse("frown@1-").unwrap();
        assert!((open.amount(100.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_smile_raises_the_cheeks_and_layers_clamp_on_top_of_speech() {
        let mut offsets = [0.0; SHAPE_COUNT];
        offsets[Shape::JawDrop] = 0.5;
        let layers = FaceLayers {
            offsets: Some(offsets),
            expressions: vec![Expression::parse("smile@1-3").unwrap()],
        };
        let times: Vec<f64> = (0..400).map(|j| j as f64 / 100.0).collect();
        let mut speech = vec![[0.0f32; SHAPE_COUNT]; times.len()];
        for (j, w) in speech.iter_mut().enumerate() {
            w[Shape::JawDrop] = if j % 2 == 0 { 0.7 } else { 0.1 };
        }
        let mut w = speech.clone();
        layers.apply(&times, &mut w);
        // Outside the span: speech plus the offset, clamped.
        assert_eq!(w[10][Shape::JawDrop], 1.0);
        assert!((w[11][Shape::JawDrop] - 0.6).abs() < 1e-6);
        assert_eq!(w[10][Shape::CheekRaiserL], 0.0);
        // Inside: the cheek raise (AU6) and the lip corners (AU12).
        assert!(w[200][Shape::CheekRaiserL] > 0.5);
        assert!(w[200][Shape::CheekRaiserR] > 0.5);
        assert!(w[200][Shape::LipCornerPullerL] > 0.5);
        assert!(w.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        // A track without a face gets the layers alone.
        let mut none = Vec::new();
        layers.apply(&times, &mut none);
        assert_eq!(none.len(), times.len());
        assert!((none[200][Shape::JawDrop] - 0.5).abs() < 1e-6);
        // No layers: untouched.
        let mut same = speech.clone();
        FaceLayers::default().apply(&times, &mut same);
        assert_eq!(same, speech);
    }
}
