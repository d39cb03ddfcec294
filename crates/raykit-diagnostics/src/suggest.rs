//! "Did you mean": the nearest of some candidates to a misspelt word, and
//! the label and fix that offer it.

use raykit_span::Span;

use crate::{Diagnostic, Edit, Fix};

/// The candidate nearest to `word` by edit distance, if it is near enough
/// to be a plausible typo (at most a third of the word's length, and at
/// least one edit).
pub fn closest_match<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    let mut best: Option<(usize, &str)> = None;
    for candidate in candidates {
        if candidate == word {
            continue;
        }
        let distance = edit_distance(word, candidate);
        if distance <= limit && best.is_none_or(|(d, _)| distance < d) {
            best = Some((distance, candidate));
        }
    }
    best.map(|(_, candidate)| candidate)
}

/// Levenshtein distance, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

impl Diagnostic {
    /// Offers `suggestion` for the word `written` at `span`: "did you mean"
    /// at the span, and a fix (not applied unasked) that writes it.
    pub fn with_suggestion(self, span: Span, written: &str, suggestion: &str) -> Diagnostic {
        self.with_label(format!("did you mean `{suggestion}`?"))
            .with_fix(Fix {
                title: format!("replace `{written}` by `{suggestion}`"),
                edits: vec![Edit {
                    span,
                    replacement: suggestion.to_owned(),
                }],
                safe: false,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("red", "redd"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn the_closest_match_needs_to_be_close() {
        assert_eq!(closest_match("redd", ["green", "red", "blue"]), Some("red"));
        assert_eq!(closest_match("mirror", ["red", "blue"]), None);
        assert_eq!(closest_match("sinn", ["sin", "sqrt"]), Some("sin"));
        assert_eq!(closest_match("spere", ["sphere", "plane"]), Some("sphere"));
    }
}
