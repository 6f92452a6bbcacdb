//! Words to phones: the CMU pronouncing dictionary (first pronunciation of
//! each word), with letter-to-sound rules for words it lacks.

use super::Phone;
use std::collections::HashMap;

/// Pronunciations by lower-case word.
#[derive(Clone, Debug, Default)]
pub struct Dictionary {
    words: HashMap<String, Vec<Phone>>,
}

impl Dictionary {
    /// Parses `word PH PH …` lines (the `cmudict-en-us.dict` layout);
    /// alternative pronunciations (`word(2)`) after the first are skipped.
    /// A phone outside the CMU set is an error naming its line.
    pub fn parse(text: &str) -> Result<Dictionary, String> {
        let mut words = HashMap::new();
        for (n, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            let Some(word) = it.next() else { continue };
            if word.ends_with(')') {
                continue;
            }
            let phones = it
                .map(|p| {
                    Phone::parse(p).ok_or_else(|| format!("line {}: unknown phone {p}", n + 1))
                })
                .collect::<Result<Vec<Phone>, String>>()?;
            if !phones.is_empty() {
                words.entry(word.to_lowercase()).or_insert(phones);
            }
        }
        Ok(Dictionary { words })
    }

    /// The dictionary's text in the same layout, sorted by word.
    pub fn to_text(&self) -> String {
        let mut keys: Vec<&String> = self.words.keys().collect();
        keys.sort();
        let mut out = String::new();
        for k in keys {
            out.push_str(k);
            for p in &self.words[k] {
                out.push(' ');
                out.push_str(p.name());
            }
            out.push('\n');
        }
        out
    }

    pub fn len(&self) -> usize {
        self.words.len()
    }

    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// All pronunciations (for the phone bigram).
    pub fn pronunciations(&self) -> impl Iterator<Item = &Vec<Phone>> {
        self.words.values()
    }

    /// The phones of `word` (lower case), and whether they came from the
    /// dictionary (false: guessed by the letter-to-sound rules).
    pub fn phones(&self, word: &str) -> (Vec<Phone>, bool) {
        match self.words.get(word) {
            Some(p) => (p.clone(), true),
            None => (letters_to_sounds(word), false),
        }
    }
}

/// Splits a transcript into lower-case words: letters, digits and inner
/// apostrophes; digits are read one by one.
pub fn words(text: &str) -> Vec<String> {
    const DIGITS: [&str; 10] = [
        "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    let mut out = Vec::new();
    for raw in text.split(|c: char| !(c.is_alphanumeric() || c == '\'' || c == '’')) {
        let w: String = raw
            .trim_matches(|c| c == '\'' || c == '’')
            .chars()
            .map(|c| if c == '’' { '\'' } else { c })
            .flat_map(char::to_lowercase)
            .collect();
        if w.is_empty() {
            continue;
        }
        let mut word = String::new();
        for c in w.chars() {
            if let Some(d) = c.to_digit(10) {
                if !word.is_empty() {
                    out.push(std::mem::take(&mut word));
                }
                out.push(DIGITS[d as usize].to_string());
            } else if c.is_ascii_alphabetic() || c == '\'' {
                word.push(c);
            }
        }
        if !word.is_empty() && word.chars().any(|c| c.is_ascii_alphabetic()) {
            out.push(word);
        }
    }
    out
}

/// A rough spelling-to-phones guess for words the dictionary lacks: the
/// common English digraphs, then one phone per letter (doubled consonants
/// read once, a final silent e, soft c and g before e, i, y).
pub fn letters_to_sounds(word: &str) -> Vec<Phone> {
    use Phone::*;
    const GROUPS: &[(&str, &[Phone])] = &[
        ("tch", &[Ch]),
        ("sch", &[S, K]),
        ("igh", &[Ay]),
        ("ch", &[Ch]),
        ("sh", &[Sh]),
        ("th", &[Th]),
        ("ph", &[F]),
        ("wh", &[W]),
        ("ck", &[K]),
        ("ng", &[Ng]),
        ("qu", &[K, W]),
        ("gh", &[]),
        ("ee", &[Iy]),
        ("ea", &[Iy]),
        ("oo", &[Uw]),
        ("ou", &[Aw]),
        ("ow", &[Ow]),
        ("oi", &[Oy]),
        ("oy", &[Oy]),
        ("ai", &[Ey]),
        ("ay", &[Ey]),
        ("au", &[Ao]),
        ("aw", &[Ao]),
        ("ie", &[Iy]),
        ("ei", &[Ey]),
        ("er", &[Er]),
        ("ir", &[Er]),
        ("ur", &[Er]),
        ("ar", &[Aa, R]),
        ("or", &[Ao, R]),
    ];
    let w: Vec<u8> = word.bytes().filter(|b| b.is_ascii_lowercase()).collect();
    let mut out: Vec<Phone> = Vec::new();
    let mut i = 0;
    'outer: while i < w.len() {
        for (g, phones) in GROUPS {
            if w[i..].starts_with(g.as_bytes()) {
                out.extend_from_slice(phones);
                i += g.len();
                continue 'outer;
            }
        }
        let c = w[i];
        let next = w.get(i + 1).copied();
        let soft = matches!(next, Some(b'e' | b'i' | b'y'));
        let phones: &[Phone] = match c {
            b'a' => &[Ae],
            b'b' => &[B],
            b'c' if soft => &[S],
            b'c' => &[K],
            b'd' => &[D],
            b'e' if i + 1 == w.len() && i > 0 => &[],
            b'e' => &[Eh],
            b'f' => &[F],
            b'g' if soft => &[Jh],
            b'g' => &[G],
            b'h' => &[Hh],
            b'i' => &[Ih],
            b'j' => &[Jh],
            b'k' => &[K],
            b'l' => &[L],
            b'm' => &[M],
            b'n' => &[N],
            b'o' => &[Aa],
            b'p' => &[P],
            b'q' => &[K],
            b'r' => &[R],
            b's' => &[S],
            b't' => &[T],
            b'u' => &[Ah],
            b'v' => &[V],
            b'w' => &[W],
            b'x' => &[K, S],
            b'y' if i == 0 => &[Y],
            b'y' => &[Iy],
            b'z' => &[Z],
            _ => &[],
        };
        // A doubled consonant is one sound.
        let doubled = i > 0 && w[i - 1] == c && !b"aeiou".contains(&c);
        if !doubled {
            out.extend_from_slice(phones);
        }
        i += 1;
    }
    if out.is_empty() {
        out.push(Phone::Ah);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transcripts_split_into_lower_case_words_and_digits() {
        assert_eq!(
            words("Hello, World! It's 42 o'clock—“fine”."),
            ["hello", "world", "it's", "four", "two", "o'clock", "fine"]
        );
        assert!(words("  ...  ").is_empty());
    }

    #[test]
    fn dictionary_words_come_from_the_dictionary_and_others_are_guessed() {
        use Phone::*;
        let d = Dictionary::parse("mama M AA M AH\nmama(2) M AH M AH\nthe DH AH\n").unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(d.phones("mama"), (vec![M, Aa, M, Ah], true));
        let (guess, known) = d.phones("bimple");
        assert!(!known);
        assert_eq!(guess, [B, Ih, M, P, L]);
        assert_eq!(letters_to_sounds("shoot"), [Sh, Uw, T]);
        assert_eq!(letters_to_sounds("cell"), [S, Eh, L]);
        assert_eq!(d.to_text(), "mama M AA M AH\nthe DH AH\n");
        assert_eq!(
            Dictionary::parse("the DH AH\nbad B QQ D\n").unwrap_err(),
            "line 2: unknown phone QQ"
        );
    }
}
