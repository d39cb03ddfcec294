//! Hostile and random input: every limit is an error that names it, and
//! nothing panics or hangs.

mod common;

use std::time::{Duration, Instant};

use common::{run, run_file, run_with, MemoryLoader};
use proptest::prelude::*;
use raykit_preprocessor::{preprocess, Limits, Options, Preprocessed, TokenSource};
use raykit_span::{SourceDb, SourceFile};

fn billion_laughs(levels: usize) -> String {
    let mut text = String::from("#define L0 sphere\n");
    for level in 1..=levels {
        let previous = level - 1;
        text.push_str(&format!("#define L{level} L{previous} L{previous}\n"));
    }
    text.push_str(&format!("L{levels}\n"));
    text
}

#[test]
fn billion_laughs_stops_at_the_token_limit() {
    let started = Instant::now();
    let run = run(&billion_laughs(30));
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "took {:?}",
        started.elapsed()
    );
    assert_eq!(run.error_codes(), vec!["expansion-limit"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert!(
        diagnostic.message.contains("50000000"),
        "{}",
        diagnostic.message
    );
    assert!(diagnostic.message.contains("the expansion-tokens limit"));
    assert_eq!(run.db.text(diagnostic.span), "L30");
    assert!(run.pre.tokens.len() < 1000);
}

#[test]
fn growth_within_the_limit_is_expanded() {
    let run = run(&billion_laughs(10));
    run.assert_clean();
    assert_eq!(run.pre.tokens.len(), 1024);
}

#[test]
fn function_like_laughs_stop_at_the_token_limit() {
    let mut text = String::from("#define F0(x) x\n");
    for level in 1..=30 {
        let previous = level - 1;
        text.push_str(&format!(
            "#define F{level}(x) F{previous}(x) F{previous}(x)\n"
        ));
    }
    text.push_str("F30(sphere)\n");
    let options = Options {
        limits: Limits {
            max_expanded_tokens: 100_000,
            ..Limits::default()
        },
        ..Options::default()
    };
    let started = Instant::now();
    let run = run_with(&text, &options, &MemoryLoader::default());
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "took {:?}",
        started.elapsed()
    );
    assert_eq!(run.error_codes(), vec!["expansion-limit"]);
    assert!(run.pre.diagnostics[0].message.contains("100000"));
    assert!(run.pre.tokens.len() <= 100_000);
}

#[test]
fn output_limit_counts_written_tokens_too() {
    let options = Options {
        limits: Limits {
            max_expanded_tokens: 10,
            ..Limits::default()
        },
        ..Options::default()
    };
    let run = run_with(&"sphere ".repeat(50), &options, &MemoryLoader::default());
    assert_eq!(run.error_codes(), vec!["expansion-limit"]);
    assert_eq!(run.pre.tokens.len(), 10);
}

#[test]
fn long_chains_of_macros_hit_the_depth_limit() {
    let mut text = String::new();
    for i in 0..1000 {
        text.push_str(&format!("#define M{i} M{}\n", i + 1));
    }
    text.push_str("M0 M0\n");
    let run = run(&text);
    assert_eq!(run.error_codes(), vec!["expansion-depth"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert!(
        diagnostic.message.contains("256")
            && diagnostic.message.contains("the most raykit follows")
    );
    assert_eq!(run.text(), "M256 M256");
}

#[test]
fn deeply_nested_calls_hit_the_depth_limit() {
    let depth = 3000;
    let text = format!(
        "#define f(x) x\n{}1{}\n",
        "f(".repeat(depth),
        ")".repeat(depth)
    );
    let run = run(&text);
    assert_eq!(run.error_codes(), vec!["expansion-depth"]);
}

#[test]
fn stray_characters_are_listed_a_hundred_times_per_file() {
    let run = run(&"@ sphere\n".repeat(1000));
    assert_eq!(run.error_codes().len(), 101);
    assert!(run.pre.diagnostics[100].message.contains("not listed"));
    assert_eq!(run.pre.tokens.len(), 1000);
}

#[test]
fn many_open_conditionals_are_fine() {
    let text = format!(
        "{}sphere\n{}",
        "#if 1\n".repeat(5000),
        "#endif\n".repeat(5000)
    );
    let run = run(&text);
    run.assert_clean();
    assert_eq!(run.text(), "sphere");
}

/// A criterion-free check that the preprocessor keeps pace with a large
/// scene without macros; the real benchmarks live elsewhere.
#[test]
fn large_plain_scene_streams_quickly() {
    let mut text = String::from("/* generated */\nsurface s diffuse 1 1 1\n");
    let triangles = 20_000;
    for i in 0..triangles {
        let x = i as f64 * 0.001;
        text.push_str(&format!(
            "triangle s {x:.6} 0.250000 1.125000  {:.6} 2.500000 -0.750000  -1.000000 {x:.6} 3.000000\n",
            x + 1.0
        ));
    }
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text("big.ray", None, text.as_str()));
    let started = Instant::now();
    let pre = preprocess(&mut db, root, &Options::default(), &MemoryLoader::default());
    let elapsed = started.elapsed();
    assert!(pre.diagnostics.is_empty(), "{:?}", pre.diagnostics);
    assert_eq!(pre.tokens.len(), 6 + triangles * 13);
    let megabytes = text.len() as f64 / 1e6;
    println!(
        "{megabytes:.1} MB in {elapsed:?}: {:.0} MB/s",
        megabytes / elapsed.as_secs_f64()
    );
    #[cfg(not(debug_assertions))]
    assert!(
        megabytes / elapsed.as_secs_f64() > 100.0,
        "too slow: {elapsed:?}"
    );
}

fn soup_piece() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "#define ",
        "#if ",
        "#ifdef ",
        "#ifndef ",
        "#elif ",
        "#else",
        "#endif",
        "#undef ",
        "#include \"x.ray\"",
        "#include <y.ray>",
        "#include X",
        "#error e",
        "#line 3",
        "#",
        "##",
        "defined",
        "defined(",
        "A",
        "B",
        "F",
        "G",
        "sphere",
        "scale",
        "(",
        ")",
        ",",
        "\n",
        " ",
        "\\\n",
        "1",
        "0",
        "-1",
        "/ 0",
        "||",
        "&&",
        "==",
        "?",
        ":",
        "/*",
        "*/",
        "/* a\nb */",
        "\"",
        "'",
        "<",
        ">",
        "@",
        "é",
        "...",
    ])
}

fn loader() -> MemoryLoader {
    MemoryLoader::default()
        .with("/p/x.ray", "#include \"root.ray\"\nA F(B)\n#if A\n")
        .with("/p/y.ray", "#define A F(\n#endif\n")
}

fn check(text: &str, options: &Options) {
    // `run_file` asserts that every span lies inside its file.
    let run = run_file(
        "root.ray",
        Some("/p/root.ray".into()),
        text,
        options,
        &loader(),
    );
    for diagnostic in &run.pre.diagnostics {
        assert!(!diagnostic.message.is_empty());
        assert!(diagnostic
            .code
            .chars()
            .all(|c| c.is_ascii_lowercase() || c == '-'));
    }
}

fn small_limits() -> Options {
    Options {
        defines: vec![
            ("F(x)".into(), Some("x x G".into())),
            ("G".into(), Some("F(G)".into())),
        ],
        include_dirs: vec!["/p".into()],
        limits: Limits {
            max_include_depth: 8,
            max_expanded_tokens: 5_000,
            max_expansion_depth: 32,
            max_file_size: 1 << 20,
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        check(&text, &Options::default());
    }

    #[test]
    fn directive_soups_never_panic(pieces in prop::collection::vec(soup_piece(), 0..80)) {
        let text: String = pieces.concat();
        check(&text, &Options::default());
        check(&text, &small_limits());
    }

    #[test]
    fn line_based_soups_never_panic(lines in prop::collection::vec(prop::collection::vec(soup_piece(), 0..8), 0..30)) {
        let text: String = lines.iter().map(|line| line.join(" ")).collect::<Vec<_>>().join("\n");
        check(&text, &small_limits());
    }
}

/// Reads `text` through a [`TokenSource`] a few tokens at a time, letting
/// each batch go as soon as it is read.
fn read_in_batches(text: &str, options: &Options, batch: usize) -> (Vec<String>, Preprocessed) {
    let mut db = SourceDb::new();
    let root = db.add(SourceFile::from_text("scene.ray", None, text));
    let loader = MemoryLoader::default();
    let mut source = TokenSource::new(&mut db, root, options, &loader);
    let mut read = Vec::new();
    loop {
        let more = source.fill(batch);
        let pending = source.pending().len();
        read.extend(
            source
                .pending()
                .iter()
                .map(|t| source.db().text(t.span).to_owned()),
        );
        source.release(pending);
        if !more {
            return (read, source.finish());
        }
    }
}

#[test]
fn released_tokens_still_count_towards_the_token_limit() {
    let text = "#define THREE sphere 1 0\n".to_owned() + &"THREE 0 0 0\n".repeat(40);
    let options = Options {
        limits: Limits {
            max_expanded_tokens: 100,
            ..Limits::default()
        },
        ..Options::default()
    };
    let whole = run_with(&text, &options, &MemoryLoader::default());
    for batch in [1, 3, 7, 64] {
        let (read, pre) = read_in_batches(&text, &options, batch);
        assert_eq!(read.join(" "), whole.text(), "batches of {batch}");
        assert_eq!(read.len(), 100);
        assert!(pre.tokens.is_empty());
        assert_eq!(pre.diagnostics, whole.pre.diagnostics, "batches of {batch}");
    }
}

#[test]
fn a_reader_in_batches_sees_what_a_whole_run_makes() {
    let text = "#define F(a, b) (a + b)\n#define G F(1, x)\nsphere G 0 0 0\n#if 1\nlist\n  box F(2, 3) 0 0 1 1 1\nend\n#endif\n".repeat(20);
    let whole = run(&text);
    for batch in [1, 2, 5, 1000] {
        let (read, pre) = read_in_batches(&text, &Options::default(), batch);
        assert_eq!(read.join(" "), whole.text(), "batches of {batch}");
        assert_eq!(pre.expansions, whole.pre.expansions);
        assert_eq!(pre.diagnostics, whole.pre.diagnostics);
    }
}
