//! The formatter's oracles on arbitrary text: formatting twice changes
//! nothing more than formatting once, and the significant tokens (kind and
//! spelling, trivia aside) are those of the input.
#![no_main]

use libfuzzer_sys::fuzz_target;
use raykit_fmt::{format, FormatOptions, Indent};

fuzz_target!(|bytes: &[u8]| {
    let Some((&style, rest)) = bytes.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    let options = FormatOptions {
        indent: if style % 2 == 0 {
            Indent::Tab
        } else {
            Indent::Spaces(style % 9)
        },
    };
    let once = format(&text, &options);
    let twice = format(&once, &options);
    assert_eq!(once, twice, "formatting is not idempotent");
    assert_eq!(
        raykit_fuzz::significant_tokens(&text),
        raykit_fuzz::significant_tokens(&once),
        "formatting changed the tokens"
    );
});
