mod common;

use common::{clean, run};

/// Whether `#if condition` takes its branch, with `defines` before it.
fn holds(defines: &str, condition: &str) -> bool {
    let text = format!("{defines}\n#if {condition}\nyes\n#else\nno\n#endif\n");
    let run = run(&text);
    run.assert_clean();
    match run.text().as_str() {
        "yes" => true,
        "no" => false,
        other => panic!("`{condition}` gave `{other}`"),
    }
}

#[test]
fn include_guards() {
    let guarded = "#ifndef SHAPES\n#define SHAPES\nsphere 1 0 0 0\n#endif\n";
    assert_eq!(clean(&format!("{guarded}{guarded}")), "sphere 1 0 0 0");
    assert_eq!(clean("#ifdef NOPE\nhidden\n#endif\nshown"), "shown");
    assert_eq!(clean("#define YES\n#ifdef YES\nshown\n#endif"), "shown");
}

#[test]
fn arithmetic() {
    let cases = [
        ("1", true),
        ("0", false),
        ("1 + 2 * 3 == 7", true),
        ("(1 + 2) * 3 == 9", true),
        ("10 / 3 == 3 && 10 % 3 == 1", true),
        ("-7 / 2 == -3", true),
        ("1 << 4 == 16 && 256 >> 4 == 16", true),
        ("(6 & 3) == 2 && (6 | 3) == 7 && (6 ^ 3) == 5", true),
        ("~0 == -1", true),
        ("!0 && !!5", true),
        ("2 < 3 && 3 > 2 && 2 <= 2 && 2 >= 3", false),
        ("1 != 1 || 0", false),
        ("1 ? 2 : 0", true),
        ("0 ? 1 : 0 ? 1 : 0", false),
        ("0x10 == 16 && 010 == 8 && 'A' == 65", true),
        ("-1 < 0u", false),
        ("18446744073709551615 == -1", true),
        ("(1, 0)", false),
        ("0 && 1 / 0", false),
        ("1 || 1 % 0", true),
        ("0 ? 1 / 0 : 1", true),
        ("unknown_name == 0", true),
        ("sphere + 1 == 1", true),
    ];
    for (condition, expected) in cases {
        assert_eq!(holds("", condition), expected, "{condition}");
    }
}

#[test]
fn defined_and_macros_in_conditions() {
    let defines = "#define VERSION 4\n#define EMPTY\n#define TWICE(x) ((x) * 2)";
    let cases = [
        ("defined(VERSION)", true),
        ("defined VERSION", true),
        ("defined ( EMPTY )", true),
        ("defined(NOPE)", false),
        ("!defined NOPE && defined(TWICE)", true),
        ("VERSION >= 4", true),
        ("VERSION - 4", false),
        ("TWICE(VERSION) == 8", true),
        ("TWICE(3) + VERSION == 10", true),
    ];
    for (condition, expected) in cases {
        assert_eq!(holds(defines, condition), expected, "{condition}");
    }
    // `defined` does not expand its operand.
    assert!(holds("#define A B", "defined(A) && !defined(B)"));
    // A macro may produce `defined`, as in cpp (its argument is expanded
    // first, so only a name that stays a name works).
    assert!(holds(
        "#define HAS(x) defined(x)\n#define FN(a) a",
        "HAS(FN) && !HAS(NOPE)"
    ));
}

#[test]
fn elif_and_else_chains() {
    let chain = |value: &str| {
        clean(&format!(
            "#define V {value}\n#if V == 1\none\n#elif V == 2\ntwo\n#elif V == 3\nthree\n#else\nother\n#endif"
        ))
    };
    assert_eq!(chain("1"), "one");
    assert_eq!(chain("2"), "two");
    assert_eq!(chain("3"), "three");
    assert_eq!(chain("9"), "other");
    let nested = "#if 1\na\n#if 0\nb\n#elif 1\nc\n#endif\n#else\n#if 1\nd\n#endif\n#endif";
    assert_eq!(clean(nested), "a c");
    // A taken branch ends the search: the later #elif is not evaluated.
    assert_eq!(clean("#if 1\na\n#elif 1/0\nb\n#endif"), "a");
    // Skipped text may hold anything but conditionals that balance.
    assert_eq!(
        clean("#if 0\n#bogus directive\n@@@ \"\n#if 1\n#endif\n#endif\nok"),
        "ok"
    );
}

#[test]
fn broken_conditions() {
    for (condition, code) in [
        ("1 / 0", "division-by-zero"),
        ("5 % 0", "division-by-zero"),
        ("", "bad-condition"),
        ("(1", "bad-condition"),
        ("1 +", "bad-condition"),
        ("1 2", "bad-condition"),
        ("1.5", "bad-condition"),
        ("X = 1", "bad-condition"),
        ("\"s\"", "bad-condition"),
        ("1 ? 2", "bad-condition"),
        ("defined", "bad-condition"),
        ("defined(", "bad-condition"),
        ("@", "bad-condition"),
    ] {
        let run = run(&format!("#if {condition}\nyes\n#else\nno\n#endif\n"));
        assert_eq!(run.error_codes(), vec![code], "{condition}");
        // A broken condition is false.
        assert_eq!(run.text(), "no", "{condition}");
    }
    let run = run("#if 4 / 0\n#endif");
    let diagnostic = run.diagnostic("division-by-zero");
    assert_eq!(run.db.text(diagnostic.span), "/");
}

#[test]
fn deeply_nested_condition_is_refused() {
    let deep = format!("{}1{}", "(".repeat(5000), ")".repeat(5000));
    let run = run(&format!("#if {deep}\nyes\n#endif"));
    assert_eq!(run.error_codes(), vec!["bad-condition"]);
    let run = common::run(&format!("#if {}1\nyes\n#endif", "!".repeat(5000)));
    assert_eq!(run.error_codes(), vec!["bad-condition"]);
}

#[test]
fn unbalanced_conditionals() {
    let run = run("a\n#endif\nb");
    assert_eq!(run.error_codes(), vec!["unmatched-conditional"]);
    assert_eq!(run.db.text(run.pre.diagnostics[0].span), "#endif");
    assert_eq!(run.text(), "a b");

    let run = common::run("#else\n#elif 1\nx");
    assert_eq!(
        run.error_codes(),
        vec!["unmatched-conditional", "unmatched-conditional"]
    );

    let run = common::run("#if 1\na\n#else\nb\n#else\nc\n#endif");
    assert_eq!(run.error_codes(), vec!["else-after-else"]);
    assert_eq!(run.text(), "a");

    let run = common::run("#if 0\n#else\n#elif 1\n#endif");
    assert_eq!(run.error_codes(), vec!["else-after-else"]);

    let run = common::run("x\n#ifdef A\n#if 1\ny\n");
    assert_eq!(
        run.error_codes(),
        vec!["unterminated-conditional", "unterminated-conditional"]
    );
    assert_eq!(run.db.text(run.pre.diagnostics[0].span), "#ifdef A");
    assert_eq!(run.db.text(run.pre.diagnostics[1].span), "#if 1");
}

#[test]
fn extra_tokens_after_else_and_endif_warn() {
    let run = run("#ifdef A\n#else A\nx\n#endif A\n");
    assert_eq!(run.codes(), vec!["extra-tokens", "extra-tokens"]);
    assert_eq!(run.text(), "x");
}

#[test]
fn error_and_warning_directives() {
    let run = run(
        "#warning check the lights\n#if 0\n#error not reached\n#endif\n#error stop here\nsphere",
    );
    assert_eq!(run.codes(), vec!["warning-directive", "error-directive"]);
    assert_eq!(run.pre.diagnostics[0].message, "check the lights");
    assert_eq!(run.pre.diagnostics[1].message, "stop here");
    assert_eq!(run.db.text(run.pre.diagnostics[1].span), "#error stop here");
    assert_eq!(run.text(), "sphere");
}

#[test]
fn accepted_and_unknown_directives() {
    assert_eq!(
        clean("#pragma once\n#line 12 \"x.ray\"\n# 7 \"y.ray\" 2\n#\n#ident \"v1\"\nsphere"),
        "sphere"
    );
    let run = run("#frobnicate now\nsphere");
    assert_eq!(run.error_codes(), vec!["unknown-directive"]);
    assert_eq!(run.db.text(run.pre.diagnostics[0].span), "frobnicate");
    assert_eq!(run.text(), "sphere");
}

#[test]
fn directives_start_their_line() {
    assert_eq!(
        clean("   \t#define A 1\n/* lead */ #define B 2\nA B"),
        "1 2"
    );
    let run = run("sphere #define A 1\nA");
    assert_eq!(run.error_codes(), vec!["stray-hash"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert_eq!(run.db.text(diagnostic.span), "#");
    assert_eq!(run.text(), "sphere A");
}

#[test]
fn comments_in_directive_lines() {
    assert_eq!(clean("#define A /* the answer */ 42 /* ! */\nA"), "42");
    assert_eq!(
        clean("#if /* c */ 1 /* c */\nyes\n#endif /* done */"),
        "yes"
    );
    // A comment may carry a directive over several lines.
    assert_eq!(
        clean("#define A 1 /* starts\n still comment */ 2\nA"),
        "1 2"
    );
    assert_eq!(clean("#define LONG 1 \\\n 2 \\\n 3\nLONG"), "1 2 3");
}

#[test]
fn unterminated_comments() {
    let text = "sphere 1\n/* never closed\ncone";
    let run = run(text);
    assert_eq!(run.error_codes(), vec!["unterminated-comment"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert_eq!(run.db.text(diagnostic.span), "/*");
    assert!(diagnostic
        .notes
        .iter()
        .any(|n| n.contains("rayshade itself hangs")));
    assert_eq!(run.text(), "sphere 1");
    let run = common::run("#define A 1 /* open\nA");
    assert_eq!(run.error_codes(), vec!["unterminated-comment"]);
    let run = common::run("#if 0\n/* open in skipped text");
    assert_eq!(
        run.error_codes(),
        vec!["unterminated-comment", "unterminated-conditional"]
    );
}

#[test]
fn invalid_characters() {
    let run = run("sphere @ 1 == 2\n#if 0\n@\n#endif");
    assert_eq!(
        run.error_codes(),
        vec!["invalid-character", "invalid-character"]
    );
    assert!(run.pre.diagnostics[0].message.contains("`@` (U+0040)"));
    assert!(run.pre.diagnostics[1].message.contains("`==`"));
    assert_eq!(run.text(), "sphere 1 2");
}
