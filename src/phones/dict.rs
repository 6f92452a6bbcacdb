//! Words to phones: the CMU pronouncing dictionary (first pronunciation of
//! each word), with letter-to-sound rules for words it lacks.

use std::collections::HashMap;

/// Pronunciations by lower-case word; phones by name.
#[derive(Clone, Debug, Default)]
pub struct Dictionary {
    words: HashMap<String, Vec<String>>,
}

impl Dictionary {
    /// Parses `word PH PH …` lines (the `cmudict-en-us.dict` layout);
    /// alternative pronunciations (`word(2)`) after the first are skipped.
    pub fn parse(text: &str) -> Dictionary {
        let mut words = HashMap::new();
        for line in text.lines() {
            let mut it = line.split_whitespace();
            let Some(word) = it.next() else { continue };
            if word.ends_with(')') {
                continue;
            }
            let phones: Vec<String> = it.map(str::to_string).collect();
            if !phones.is_empty() {
                words.entry(word.to_lowercase()).or_insert(phones);
            }
        }
        Dictionary { words }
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
                out.push_str(p);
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
    pub fn pronunciations(&self) -> impl Iterator<Item = &Vec<String>> {
        self.words.values()
    }

    /// The phones of `word` (lower case), and whether they came from the
    /// dictionary (false: guessed by the letter-to-sound rules).
    pub fn phones(&self, word: &str) -> (Vec<String>, bool) {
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
pub fn letters_to_sounds(word: &str) -> Vec<String> {
    const GROUPS: &[(&str, &[&str])] = &[
        ("tch", &["CH"]),
        ("sch", &["S", "K"]),
        ("igh", &["AY"]),
        ("ch", &["CH"]),
        ("sh", &["SH"]),
        ("th", &["TH"]),
        ("ph", &["F"]),
        ("wh", &["W"]),
        ("ck", &["K"]),
        ("ng", &["NG"]),
        ("qu", &["K", "W"]),
        ("gh", &[]),
        ("ee", &["IY"]),
        ("ea", &["IY"]),
        ("oo", &["UW"]),
        ("ou", &["AW"]),
        ("ow", &["OW"]),
        ("oi", &["OY"]),
        ("oy", &["OY"]),
        ("ai", &["EY"]),
        ("ay", &["EY"]),
        ("au", &["AO"]),
        ("aw", &["AO"]),
        ("ie", &["IY"]),
        ("ei", &["EY"]),
        ("er", &["ER"]),
        ("ir", &["ER"]),
        ("ur", &["ER"]),
        ("ar", &["AA", "R"]),
        ("or", &["AO", "R"]),
    ];
    let w: Vec<u8> = word.bytes().filter(|b| b.is_ascii_lowercase()).collect();
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    'outer: while i < w.len() {
        for (g, phones) in GROUPS {
            if w[i..].starts_with(g.as_bytes()) {
                out.extend(phones.iter().map(|p| p.to_string()));
                i += g.len();
                continue 'outer;
            }
        }
        let c = w[i];
        let next = w.get(i + 1).copied();
        let soft = matches!(next, Some(b'e' | b'i' | b'y'));
        let phones: &[&str] = match c {
            b'a' => &["AE"],
            b'b' => &["B"],
            b'c' if soft => &["S"],
            b'c' => &["K"],
            b'd' => &["D"],
            b'e' if i + 1 == w.len() && i > 0 => &[],
            b'e' => &["EH"],
            b'f' => &["F"],
            b'g' if soft => &["JH"],
            b'g' => &["G"],
            b'h' => &["HH"],
            b'i' => &["IH"],
            b'j' => &["JH"],
            b'k' => &["K"],
            b'l' => &["L"],
            b'm' => &["M"],
            b'n' => &["N"],
            b'o' => &["AA"],
            b'p' => &["P"],
            b'q' => &["K"],
            b'r' => &["R"],
            b's' => &["S"],
            b't' => &["T"],
            b'u' => &["AH"],
            b'v' => &["V"],
            b'w' => &["W"],
            b'x' => &["K", "S"],
            b'y' if i == 0 => &["Y"],
            b'y' => &["IY"],
            b'z' => &["Z"],
            _ => &[],
        };
        // A doubled consonant is one sound.
        let doubled = i > 0 && w[i - 1] == c && !b"aeiou".contains(&c);
        if !doubled {
            out.extend(phones.iter().map(|p| p.to_string()));
        }
        i += 1;
    }
    if out.is_empty() {
        out.push("AH".to_string());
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
        let d = Dictionary::parse("mama M AA M AH\nmama(2) M AH M AH\nthe DH AH\n");
        assert_eq!(d.len(), 2);
        assert_eq!(
            d.phones("mama"),
            (vec!["M".into(), "AA".into(), "M".into(), "AH".into()], true)
        );
        let (guess, known) = d.phones("bimple");
        assert!(!known);
        assert_eq!(guess, ["B", "IH", "M", "P", "L"]);
        assert_eq!(letters_to_sounds("shoot"), ["SH", "UW", "T"]);
        assert_eq!(letters_to_sounds("cell"), ["S", "EH", "L"]);
    }
}
