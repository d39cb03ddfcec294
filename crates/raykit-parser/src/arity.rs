//! How many numbers each keyword takes, and the words that say so.
//! The grammar reads every run of numbers whole, then checks its length
//! here, so a wrong count is reported in the user's terms
//! ("`sphere` takes a radius and a centre: 4 numbers, found 3") instead of
//! as an unexpected token somewhere after the run.

use std::fmt::Write;

#[derive(Clone, Copy, Debug)]
pub(crate) enum Count {
    Exactly(usize),
    OneOf(&'static [usize]),
    /// `base + step * k` for some k >= `min_steps`.
    Steps {
        base: usize,
        step: usize,
        min_steps: usize,
    },
}

impl Count {
    pub fn accepts(self, n: usize) -> bool {
        match self {
            Count::Exactly(k) => n == k,
            Count::OneOf(ks) => ks.contains(&n),
            Count::Steps {
                base,
                step,
                min_steps,
            } => n >= base + step * min_steps && (n - base).is_multiple_of(step),
        }
    }

    fn describe(self) -> String {
        match self {
            Count::Exactly(1) => "1 number".to_owned(),
            Count::Exactly(k) => format!("{k} numbers"),
            Count::OneOf(ks) => {
                let mut text = String::new();
                for (i, k) in ks.iter().enumerate() {
                    if i > 0 {
                        text.push_str(if i + 1 == ks.len() { " or " } else { ", " });
                    }
                    let _ = write!(text, "{k}");
                }
                text.push_str(" numbers");
                text
            }
            Count::Steps {
                base,
                step,
                min_steps,
            } => {
                let least = base + step * min_steps;
                if base == 0 {
                    format!("a multiple of {step} numbers, at least {least}")
                } else {
                    format!("{base} plus a multiple of {step} numbers, at least {least}")
                }
            }
        }
    }
}

/// A keyword's numeric arguments.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Signature {
    pub keyword: &'static str,
    /// What the numbers mean, in the Guide's words.
    pub meaning: &'static str,
    pub count: Count,
}

impl Signature {
    pub const fn new(keyword: &'static str, meaning: &'static str, count: Count) -> Self {
        Signature {
            keyword,
            meaning,
            count,
        }
    }

    pub fn mismatch(&self, found: usize) -> Option<String> {
        if self.count.accepts(found) {
            return None;
        }
        Some(format!(
            "`{}` takes {}: {}, found {}",
            self.keyword,
            self.meaning,
            self.count.describe(),
            found
        ))
    }
}

pub(crate) const fn exactly(keyword: &'static str, meaning: &'static str, n: usize) -> Signature {
    Signature::new(keyword, meaning, Count::Exactly(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_what_was_expected() {
        let sphere = exactly("sphere", "a radius and a centre", 4);
        assert_eq!(sphere.mismatch(4), None);
        assert_eq!(
            sphere.mismatch(3).as_deref(),
            Some("`sphere` takes a radius and a centre: 4 numbers, found 3")
        );
        let fov = Signature::new(
            "fov",
            "a horizontal and an optional vertical angle",
            Count::OneOf(&[1, 2]),
        );
        assert_eq!(
            fov.mismatch(3).as_deref(),
            Some(
                "`fov` takes a horizontal and an optional vertical angle: 1 or 2 numbers, found 3"
            )
        );
        let polygon = Signature::new(
            "polygon",
            "its vertices",
            Count::Steps {
                base: 0,
                step: 3,
                min_steps: 3,
            },
        );
        assert!(polygon.mismatch(12).is_none());
        assert!(polygon
            .mismatch(6)
            .unwrap()
            .contains("a multiple of 3 numbers, at least 9"));
    }
}
