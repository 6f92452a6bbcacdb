//! Words to phones: the CMU pronouncing dictionary (first pronunciation of
//! each word), with letter-to-sound rules for words it lacks, and the
//! lexical stress of each word's vowels where a stress table gives it (the
//! Sphinx dictionary the phones come from has dropped CMU's stress digits;
//! `assets/phones/stress.txt.gz` restores them from the full CMU
//! dictionary, see [`Dictionary::stress_table`]).

use super::Phone;
use std::collections::HashMap;

/// Pronunciations by lower-case word.
#[derive(Clone, Debug, Default)]
pub struct Dictionary {
    words: HashMap<String, Vec<Phone>>,
    /// Per word, the CMU stress digit of each vowel in order (0 none, 1
    /// primary, 2 secondary).
    stress: HashMap<String, Vec<u8>>,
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
        Ok(Dictionary {
            words,
            stress: HashMap::new(),
        })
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

    /// Adds lexical stress from `table` (lines `word digits`, one CMU stress
    /// digit per vowel of the word's pronunciation: 0 none, 1 primary, 2
    /// secondary; the layout [`Dictionary::stress_table`] writes). Lines for
    /// words the dictionary lacks, or whose digits do not match its
    /// pronunciation's vowels, are skipped; a malformed line is an error
    /// naming it. Returns how many words got their stress.
    pub fn add_stress(&mut self, table: &str) -> Result<usize, String> {
        let mut added = 0;
        for (n, line) in table.lines().enumerate() {
            let mut it = line.split_whitespace();
            let Some(word) = it.next() else { continue };
            // A word without vowels (`fs`) has no digits.
            let digits = it.next().unwrap_or("");
            if it.next().is_some() {
                return Err(format!("line {}: expected `word digits`", n + 1));
            }
            let stress: Vec<u8> = digits
                .bytes()
                .map(|b| match b {
                    b'0'..=b'2' => Ok(b - b'0'),
                    _ => Err(format!(
                        "line {}: stress digits are 0, 1 or 2, not {digits}",
                        n + 1
                    )),
                })
                .collect::<Result<_, _>>()?;
            let Some(phones) = self.words.get(word) else {
                continue;
            };
            if phones.iter().filter(|p| p.is_vowel()).count() == stress.len() {
                self.stress.insert(word.to_string(), stress);
                added += 1;
            }
        }
        Ok(added)
    }

    /// The stress digits of `word`'s vowels, in order (`None`: unknown).
    pub fn stress(&self, word: &str) -> Option<&[u8]> {
        self.stress.get(word).map(|s| s.as_slice())
    }

    /// The stress table of this dictionary's words from a CMU dictionary
    /// that keeps the stress digits (`cmudict.dict` of the cmudict project:
    /// `word AH0 B AE1 N D AH0 N`, alternatives as `word(2)`, `#` comments):
    /// for each word, the digits of the first pronunciation whose phones
    /// are this dictionary's; sorted by word, one `word digits` line each.
    pub fn stress_table(&self, stressed: &str) -> String {
        let mut found: HashMap<&str, String> = HashMap::new();
        for line in stressed.lines() {
            let line = line.split('#').next().unwrap_or("");
            let mut it = line.split_whitespace();
            let Some(entry) = it.next() else { continue };
            let word = entry.split('(').next().unwrap_or(entry).to_lowercase();
            let Some((key, mine)) = self.words.get_key_value(word.as_str()) else {
                continue;
            };
            if found.contains_key(key.as_str()) {
                continue;
            }
            let tokens: Vec<&str> = it.collect();
            let phones: Option<Vec<Phone>> = tokens.iter().map(|t| Phone::parse(t)).collect();
            if phones.as_ref() != Some(mine) {
                continue;
            }
            let digits: String = tokens
                .iter()
                .filter_map(|t| t.chars().last().filter(|c| c.is_ascii_digit()))
                .collect();
            if digits.len() == mine.iter().filter(|p| p.is_vowel()).count() {
                found.insert(key.as_str(), digits);
            }
        }
        let mut keys: Vec<&&str> = found.keys().collect();
        keys.sort();
        let mut out = String::new();
        for k in keys {
            out.push_str(k);
            out.push(' ');
            out.push_str(&found[*k]);
            out.push('\n');
        }
        out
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

    #[test]
    fn stress_comes_from_the_stressed_dictionary_where_the_phones_agree() {
        let mut d =
            Dictionary::parse("abandon AH B AE N D AH N\nthe DH AH\nread R IY D\n").unwrap();
        assert_eq!(d.stress("abandon"), None);
        let stressed = "# a comment\nabandon AH0 B AE1 N D AH0 N\nread R EH1 D\nread(2) R IY1 D\nthe DH AH0 # function word\nzebra Z IY1 B R AH0\n";
        let table = d.stress_table(stressed);
        // The first pronunciation with the same phones; words the
        // dictionary lacks are left out.
        assert_eq!(table, "abandon 010\nread 1\nthe 0\n");
        assert_eq!(d.add_stress(&table), Ok(3));
        assert_eq!(d.stress("abandon"), Some(&[0, 1, 0][..]));
        assert_eq!(d.stress("read"), Some(&[1][..]));
        // Digits that do not fit the vowels are skipped; bad ones are errors.
        assert_eq!(d.add_stress("the 01\nzebra 10\n"), Ok(0));
        assert_eq!(d.stress("the"), Some(&[0][..]));
        assert_eq!(
            d.add_stress("the 0\nread 7\n").unwrap_err(),
            "line 2: stress digits are 0, 1 or 2, not 7"
        );
        assert!(d.add_stress("the 0 1\n").unwrap_err().contains("line 1"));
        // A word without vowels has no digits, and the lines after it
        // still count.
        let mut e = Dictionary::parse("fs F S\nthe DH AH\n").unwrap();
        assert_eq!(e.stress_table("fs F S\nthe DH AH0\n"), "fs \nthe 0\n");
        assert_eq!(e.add_stress("fs \nthe 0\n"), Ok(2));
        assert_eq!(e.stress("the"), Some(&[0][..]));
    }
}
