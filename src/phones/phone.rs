//! The phone set the recogniser hears and the lip sync reads: the 39 phones
//! of the CMU Pronouncing Dictionary (the Sphinx US-English model's base
//! phones) and silence. Each phone knows its viseme class, its Rhubarb Lip
//! Sync mouth shape and whether it is a vowel, so the mouth, the mouth cues
//! and the lip-sync scores classify phones by one table.

/// The viseme classes: phones that look alike on the lips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Viseme {
    Rest,
    /// p b m
    Bilabial,
    /// f v
    Labiodental,
    /// th dh
    Dental,
    /// w uw ow uh r er
    Rounded,
    /// aa ae ah ao aw ay oy
    Open,
    /// iy ih eh ey y
    Spread,
    /// s z sh zh ch jh
    Sibilant,
    /// t d n l k g ng hh
    Other,
}

/// Declares the phones once: the enum, the Sphinx names and the classes.
macro_rules! phone_set {
    ($($variant:ident => $name:literal, $viseme:ident, $rhubarb:literal, $vowel:literal;)*) => {
        /// A phone of the CMU set, or silence (fillers and noise read as
        /// silence).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Phone {
            $($variant,)*
        }

        impl Phone {
            /// Every phone, silence last.
            pub const ALL: &'static [Phone] = &[$(Phone::$variant,)*];

            /// The Sphinx name (`AA`, `M`, `SIL`).
            pub const fn name(self) -> &'static str {
                match self {
                    $(Phone::$variant => $name,)*
                }
            }

            /// The phone's viseme class.
            pub const fn viseme(self) -> Viseme {
                match self {
                    $(Phone::$variant => Viseme::$viseme,)*
                }
            }

            /// Rhubarb Lip Sync's mouth shape: A closed (p b m), B slightly
            /// open with teeth together (most consonants, ee), C open (eh,
            /// ae, ah), D wide open (aa), E slightly rounded (ao, er), F
            /// puckered (uw, ow, w), G teeth on the lower lip (f v), H tongue
            /// raised (l), X rest.
            pub const fn rhubarb(self) -> char {
                match self {
                    $(Phone::$variant => $rhubarb,)*
                }
            }

            /// Whether the phone is a vowel (a syllable nucleus).
            pub const fn is_vowel(self) -> bool {
                match self {
                    $(Phone::$variant => $vowel,)*
                }
            }
        }
    };
}

phone_set! {
    Aa => "AA", Open, 'D', true;
    Ae => "AE", Open, 'C', true;
    Ah => "AH", Open, 'C', true;
    Ao => "AO", Open, 'E', true;
    Aw => "AW", Open, 'D', true;
    Ay => "AY", Open, 'D', true;
    B => "B", Bilabial, 'A', false;
    Ch => "CH", Sibilant, 'B', false;
    D => "D", Other, 'B', false;
    Dh => "DH", Dental, 'B', false;
    Eh => "EH", Spread, 'C', true;
    Er => "ER", Rounded, 'E', true;
    Ey => "EY", Spread, 'C', true;
    F => "F", Labiodental, 'G', false;
    G => "G", Other, 'B', false;
    Hh => "HH", Other, 'C', false;
    Ih => "IH", Spread, 'B', true;
    Iy => "IY", Spread, 'B', true;
    Jh => "JH", Sibilant, 'B', false;
    K => "K", Other, 'B', false;
    L => "L", Other, 'H', false;
    M => "M", Bilabial, 'A', false;
    N => "N", Other, 'B', false;
    Ng => "NG", Other, 'B', false;
    Ow => "OW", Rounded, 'F', true;
    Oy => "OY", Open, 'E', true;
    P => "P", Bilabial, 'A', false;
    R => "R", Rounded, 'E', false;
    S => "S", Sibilant, 'B', false;
    Sh => "SH", Sibilant, 'B', false;
    T => "T", Other, 'B', false;
    Th => "TH", Dental, 'B', false;
    Uh => "UH", Rounded, 'E', true;
    Uw => "UW", Rounded, 'F', true;
    V => "V", Labiodental, 'G', false;
    W => "W", Rounded, 'F', false;
    Y => "Y", Spread, 'B', false;
    Z => "Z", Sibilant, 'B', false;
    Zh => "ZH", Sibilant, 'B', false;
    Sil => "SIL", Rest, 'X', false;
}

impl Phone {
    /// The phone of a Sphinx name, any case, a lexical-stress digit allowed
    /// (`AH0`, `iy1`); `None` for names outside the set.
    pub fn parse(name: &str) -> Option<Phone> {
        let base = name.trim().trim_end_matches(|c: char| c.is_ascii_digit());
        Phone::ALL
            .iter()
            .copied()
            .find(|p| p.name().eq_ignore_ascii_case(base))
    }

    /// Whether the lips close for the phone (p, b, m).
    pub const fn is_bilabial(self) -> bool {
        matches!(self.viseme(), Viseme::Bilabial)
    }
}

impl std::fmt::Display for Phone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_nine_phones_and_silence_with_unique_names() {
        assert_eq!(Phone::ALL.len(), 40);
        for p in Phone::ALL {
            assert_eq!(Phone::parse(p.name()), Some(*p));
            assert_eq!(
                Phone::ALL.iter().filter(|q| q.name() == p.name()).count(),
                1
            );
        }
        assert_eq!(Phone::parse("ah0"), Some(Phone::Ah));
        assert_eq!(Phone::parse("IY1"), Some(Phone::Iy));
        assert_eq!(Phone::parse("+NSN+"), None);
        assert_eq!(Phone::parse(""), None);
    }

    #[test]
    fn classes_agree_with_each_other() {
        let vowels: Vec<&str> = Phone::ALL
            .iter()
            .filter(|p| p.is_vowel())
            .map(|p| p.name())
            .collect();
        assert_eq!(
            vowels,
            [
                "AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY", "UH",
                "UW"
            ]
        );
        for p in Phone::ALL {
            // Rhubarb's closed mouth is exactly the bilabials; its rest is silence.
            assert_eq!(p.rhubarb() == 'A', p.is_bilabial(), "{p}");
            assert_eq!(p.rhubarb() == 'X', *p == Phone::Sil, "{p}");
            assert_eq!(p.viseme() == Viseme::Rest, *p == Phone::Sil, "{p}");
        }
    }
}
