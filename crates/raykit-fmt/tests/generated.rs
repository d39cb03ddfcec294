//! The four guarantees on generated scenes: random items (some broken),
//! nesting, comments, directives and blank lines in random places.

mod common;

use proptest::prelude::*;

const LEAVES: &[&str] = &[
    "fov 45.",
    "eyep 0 -8 0 rotate 0 0 1 (10 * dtor)",
    "light 1 point 0 0 5 noshadow",
    "surface s ambient .1 .2 .3 diffuse 1. 0 0 specpow 20",
    "surface t diffuse .5 .5 .5",
    "sphere 1 0 0 0",
    "sphere s .5 1 - 1 0 translate 1 0 0 scale 2 2 2",
    "box t 0 0 0 1 1 1 texture checker s scale .5 .5 .5",
    "triangle s 0 0 0 1 0 0 0 1 0",
    "poly 0 0 0 1 0 0 1 1 0 0 1 0",
    "blob s .5 1 .5 0 0 0 1 .5 1 0 0",
    "cone ambient .1 .1 .1 diffuse .2 .2 .2 1 0 0 0 .5 0 0 1",
    "plane 0 0 0 0 0 1 texture image grid.img map planar tile 2 2",
    "define k (linear(0, 0, 10, 1))",
    // Broken: too few numbers, an unclosed parenthesis, a stray `)`.
    "sphere 1 2 3",
    "disc 1 (0 + 0 0 1",
    "background 1 ) 1",
];

const SEPARATORS: &[&str] = &[
    " ",
    " ",
    " ",
    "  ",
    "\t",
    "\n",
    "\n\t",
    "\n\n",
    "\n\n\n  ",
    " /* c */ ",
    "/*d*/",
    "\n/* own line */\n",
    " /* trailing */\n",
    "\n#define X 1\n",
    "\n#if 0\nnot a scene\n#endif\n",
];

fn words(text: &str) -> Vec<String> {
    text.split_whitespace().map(str::to_owned).collect()
}

fn item() -> impl Strategy<Value = Vec<String>> {
    prop::sample::select(LEAVES)
        .prop_map(words)
        .prop_recursive(4, 40, 5, |inner| {
            (
                prop::sample::select(&["list", "union", "grid 2 2 1", "name o list"][..]),
                prop::collection::vec(inner, 0..5),
                prop::sample::select(&["", "translate 1 0 0", "scale 2 2 2 rotate 1 0 0 9"][..]),
            )
                .prop_map(|(head, body, tail)| {
                    let mut all = words(head);
                    all.extend(body.into_iter().flatten());
                    all.push("end".to_owned());
                    all.extend(words(tail));
                    all
                })
        })
}

fn scene() -> impl Strategy<Value = String> {
    prop::collection::vec(item(), 0..8)
        .prop_flat_map(|items| {
            let words: Vec<String> = items.concat();
            let gaps = prop::collection::vec(prop::sample::select(SEPARATORS), words.len() + 1);
            (Just(words), gaps)
        })
        .prop_map(|(words, gaps)| {
            let mut text = String::new();
            for (word, gap) in words.iter().zip(&gaps) {
                text.push_str(gap);
                text.push_str(word);
            }
            text.push_str(gaps.last().copied().unwrap_or_default());
            text
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn generated_scenes_keep_the_four_guarantees(text in scene()) {
        common::assert_guarantees("generated", &text, None);
    }
}
