//! The value of a number token. Most of a large scene's bytes are short
//! decimals such as `261.4487012`; for those an integer mantissa divided by
//! an exact power of ten is already the correctly rounded value (Clinger's
//! fast path), which is several times cheaper than the general parser.
//! Everything else (exponents, long mantissas) goes to the standard
//! library, so both paths give the same, correctly rounded, result.

/// Powers of ten that are exact in an f64.
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The largest integer below which every integer is exact in an f64.
const MAX_EXACT_MANTISSA: u64 = 1 << 53;

/// Any 19 digits fit a u64 (10^19 - 1 < 2^64), so a text no longer than
/// this needs no overflow checks while its digits are gathered.
const MAX_SHORT_LENGTH: usize = 19;

/// The lexer only makes number tokens of digits, one '.', and an exponent,
/// all of which f64 parsing accepts; `1e400` becomes infinity. Bytes, not
/// a `str`: see [`raykit_span::SourceDb::bytes`].
#[inline]
pub(crate) fn value(bytes: &[u8]) -> f64 {
    short_decimal(bytes).unwrap_or_else(|| standard(bytes))
}

/// Out of line: inlined into every reader of numbers, the fast path stays
/// small.
#[inline(never)]
fn standard(bytes: &[u8]) -> f64 {
    std::str::from_utf8(bytes)
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(f64::NAN)
}

#[inline]
fn short_decimal(bytes: &[u8]) -> Option<f64> {
    if bytes.is_empty() || bytes.len() > MAX_SHORT_LENGTH {
        return None;
    }
    // The digits before the point, then those after it, each in a loop of
    // its own: one test a byte instead of three.
    let mut mantissa: u64 = 0;
    let mut rest = read_digits(bytes, &mut mantissa);
    let mut fraction_digits = 0;
    if let [b'.', fraction @ ..] = rest {
        rest = read_digits(fraction, &mut mantissa);
        fraction_digits = fraction.len() - rest.len();
    }
    if !rest.is_empty() {
        return None;
    }
    let scale = EXACT_POWERS_OF_TEN[fraction_digits];
    (mantissa <= MAX_EXACT_MANTISSA).then(|| mantissa as f64 / scale)
}

/// Adds the leading digits of `bytes` to `mantissa`; gives what follows.
#[inline]
fn read_digits<'b>(bytes: &'b [u8], mantissa: &mut u64) -> &'b [u8] {
    let mut rest = bytes;
    while let [byte, after @ ..] = rest {
        let digit = byte.wrapping_sub(b'0');
        if digit >= 10 {
            break;
        }
        *mantissa = *mantissa * 10 + u64::from(digit);
        rest = after;
    }
    rest
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_form_of_number_has_its_value() {
        for (text, expected) in [
            ("0", 0.0),
            ("1.", 1.0),
            (".5", 0.5),
            ("261.4487012", 261.4487012),
            ("0.1", 0.1),
            ("1e3", 1000.0),
            ("2.5E-2", 0.025),
            ("12345678901234567890123", 1.2345678901234568e22),
            ("18446744073709551617", 1.8446744073709552e19),
            ("99999999999999999999.5", 1e20),
            ("0000000000000000000.5", 0.5),
            ("9007199254740993", 9007199254740992.0),
        ] {
            assert_eq!(value(text.as_bytes()), expected, "{text}");
        }
        assert_eq!(value(b"1e400"), f64::INFINITY);
    }

    proptest! {
        #[test]
        fn the_fast_path_agrees_with_the_standard_parser(
            whole in "[0-9]{0,22}",
            fraction in proptest::option::of("[0-9]{0,22}"),
        ) {
            let text = match &fraction {
                Some(fraction) => format!("{whole}.{fraction}"),
                None => whole.clone(),
            };
            prop_assume!(text.bytes().any(|b| b.is_ascii_digit()));
            let expected: f64 = text.parse().unwrap();
            prop_assert_eq!(value(text.as_bytes()).to_bits(), expected.to_bits());
        }
    }
}
