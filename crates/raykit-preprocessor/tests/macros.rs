mod common;

use common::{clean, run, run_with, MemoryLoader};
use raykit_preprocessor::{ExpansionId, Options, TokenKind};

#[test]
fn object_like_macros() {
    assert_eq!(clean("#define OCTAVES 6\nfbm OCTAVES"), "fbm 6");
    assert_eq!(clean("#define EMPTY\nsphere EMPTY 1"), "sphere 1");
    assert_eq!(clean("#define LACUNARITY\t2.\nLACUNARITY"), "2.");
}

#[test]
fn function_like_macros_with_arguments() {
    assert_eq!(
        clean("#define EXPAND(x)\tscale x x x\nEXPAND(0.7)"),
        "scale 0.7 0.7 0.7"
    );
    assert_eq!(
        clean("#define AT(x, y, z) translate x y z\nAT(1, -2, (3 + 4))"),
        "translate 1 - 2 ( 3 + 4 )"
    );
    // Commas inside parentheses do not split arguments.
    assert_eq!(
        clean("#define FIRST(a, b) a\nFIRST((1, 2), 3)"),
        "( 1 , 2 )"
    );
    assert_eq!(clean("#define NONE() sphere\nNONE()"), "sphere");
    assert_eq!(clean("#define ONE(x) sphere x\nONE()"), "sphere");
}

#[test]
fn arguments_may_span_lines() {
    assert_eq!(clean("#define P(a, b) a b\nP(1,\n  2)"), "1 2");
}

#[test]
fn function_like_name_without_parenthesis_is_left_alone() {
    assert_eq!(clean("#define F(x) x x\nF sphere F (1)"), "F sphere 1 1");
}

#[test]
fn nested_macros_and_rescanning() {
    assert_eq!(clean("#define A B\n#define B 7\nA"), "7");
    // Defined after A: expansion happens at use, not at definition.
    assert_eq!(clean("#define A B\nA\n#define B 7\nA"), "B 7");
    assert_eq!(
        clean("#define TWICE(x) x x\n#define SIX TWICE(3) TWICE(3) TWICE(3)\nSIX"),
        "3 3 3 3 3 3"
    );
    // The result of one macro may name another that takes the following `(`.
    assert_eq!(clean("#define F(x) x x\n#define G F\nG(1)"), "1 1");
    assert_eq!(
        clean("#define ID(x) x\n#define S scale\nID(S) ID(ID(S 2))"),
        "scale scale 2"
    );
    // Arguments are expanded before substitution.
    assert_eq!(clean("#define N 5\n#define SQ(x) x x\nSQ(N)"), "5 5");
}

#[test]
fn self_referential_macros_terminate() {
    assert_eq!(clean("#define a a\na"), "a");
    assert_eq!(clean("#define a b\n#define b a\na b"), "a b");
    assert_eq!(
        clean("#define scale scale 2\nsphere scale"),
        "sphere scale 2"
    );
    assert_eq!(clean("#define f(x) x f\nf(1)(2)"), "1 f ( 2 )");
    // A painted name stays unexpanded after it leaves its macro.
    assert_eq!(
        clean("#define f(x) g(x)\n#define g(x) x\n#define h f(h)\nh"),
        "h"
    );
}

#[test]
fn tricky_cases_match_gcc() {
    // Each checked against `cpp -P`.
    let cases = [
        ("#define f(a) a*g\n#define g(a) f(a)\nf(2)(9)", "2 * 9 * g"),
        (
            "#define obj(x) x\n#define F obj\nF(F)(1) F (2)",
            "obj ( 1 ) 2",
        ),
        (
            "#define ID(x) x\nID(ID)(3) ID(ID(ID))(4)",
            "ID ( 3 ) ID ( 4 )",
        ),
        ("#define A B C\n#define B(x) x\n#define C (5)\nA", "B ( 5 )"),
        (
            "#define L(x) x R\n#define R(y) y L\nL(1)(2)(3)(4)",
            "1 2 3 4 L",
        ),
        (
            "#define AA BB\n#define BB AA\n#define f(x) x\nf(AA) f(BB)",
            "AA BB",
        ),
        (
            "#define f(x,y) y x\nf(,) f((a,b),c) f( 1 , 2 )",
            "c ( a , b ) 2 1",
        ),
        ("#define q(x) x\nq(q)(q)(1)", "q ( q ) ( 1 )"),
        // A name read into a call's arguments inside its own expansion
        // stays painted even after that expansion ends.
        ("#define n(x) x\n#define m n(m\nm))", "m )"),
    ];
    for (text, expected) in cases {
        assert_eq!(clean(text), expected, "{text}");
    }
}

#[test]
fn keywords_can_be_macro_names() {
    let run = run("#define sphere cone\nsphere 1");
    run.assert_clean();
    assert_eq!(run.text(), "cone 1");
    assert_eq!(run.pre.tokens[0].kind, TokenKind::KwCone);
}

#[test]
fn output_tokens_are_rayshade_tokens() {
    let run = run("#define IMG /usr/u/utah/img/mandrill.rle\n#define NAME s-1\nIMG NAME");
    run.assert_clean();
    let kinds: Vec<_> = run.pre.tokens.iter().map(|t| t.kind).collect();
    assert_eq!(kinds, vec![TokenKind::Filename, TokenKind::Name]);
}

#[test]
fn wrong_argument_count_is_an_error() {
    let run = run("#define EXPAND(x) scale x x x\nEXPAND(1, 2)\nEXPAND()");
    let diagnostic = run.diagnostic("macro-arguments");
    assert_eq!(
        diagnostic.message,
        "macro `EXPAND` takes 1 argument, but 2 were given"
    );
    assert_eq!(run.db.text(diagnostic.span), "EXPAND(1, 2)");
    assert_eq!(run.db.text(diagnostic.related[0].span), "EXPAND");
    let run = run_with(
        "#define P(a, b) a b\nP(1)",
        &Options::default(),
        &MemoryLoader::default(),
    );
    assert_eq!(
        run.diagnostic("macro-arguments").message,
        "macro `P` takes 2 arguments, but 1 was given"
    );
}

#[test]
fn unterminated_call_keeps_its_tokens() {
    let run = run("#define F(x) x\nsphere F(1 2");
    assert_eq!(run.error_codes(), vec!["unterminated-macro-call"]);
    assert_eq!(run.text(), "sphere F ( 1 2");
}

#[test]
fn stringizing_and_pasting_are_refused() {
    let run = run("#define S(x) #x\n#define P(a, b) a ## b\nS(1) P(1, 2) sphere");
    assert_eq!(
        run.error_codes(),
        vec!["unsupported-macro", "unsupported-macro"]
    );
    assert!(run.pre.diagnostics[0].message.contains("stringizing"));
    assert!(run.pre.diagnostics[1].message.contains("token pasting"));
    assert!(run.pre.diagnostics[1]
        .message
        .contains("not supported by raykit"));
    assert_eq!(run.text(), "sphere");
}

#[test]
fn redefinition_with_a_different_body_warns() {
    let same = run("#define A 1 /* one */\n#define A   1\nA");
    same.assert_clean();
    let run = run("#define A 1\n#define A 2\nA");
    assert_eq!(run.codes(), vec!["macro-redefined"]);
    assert!(!run.pre.has_errors());
    assert_eq!(run.text(), "2");
    assert_eq!(run.db.text(run.pre.diagnostics[0].related[0].span), "A");
}

#[test]
fn undef_removes_a_macro() {
    assert_eq!(clean("#define A 1\nA\n#undef A\nA"), "1 A");
    assert_eq!(clean("#undef NEVER_DEFINED\nx"), "x");
}

#[test]
fn every_define_is_recorded() {
    let run = run("#define A 1\n#define F(x, y) x\n#undef A\n#define A 3");
    let names: Vec<_> = run
        .pre
        .macros
        .iter()
        .map(|m| (m.name.as_str(), m.params.clone()))
        .collect();
    assert_eq!(
        names,
        vec![
            ("A", None),
            ("F", Some(vec!["x".to_string(), "y".to_string()])),
            ("A", None)
        ]
    );
    assert_eq!(
        run.db.text(run.pre.macros[1].directive),
        "#define F(x, y) x"
    );
    assert_eq!(run.db.text(run.pre.macros[1].name_span), "F");
}

#[test]
fn macro_output_maps_to_definition_and_site() {
    let text = "#define EXPAND(x)\tscale x x x\nsphere EXPAND(0.7)\n";
    let run = run(text);
    run.assert_clean();
    let tokens = &run.pre.tokens;
    assert_eq!(tokens[0].expansion, ExpansionId::NONE);
    assert_eq!(run.pre.site(&tokens[0]), tokens[0].span);
    let scale = tokens[1];
    // `scale` is written in the #define body, `0.7` at the use.
    assert_eq!(scale.span.start as usize, text.find("scale").unwrap());
    assert_eq!(tokens[2].span.start as usize, text.find("0.7").unwrap());
    for token in &tokens[1..] {
        assert_eq!(run.db.text(run.pre.site(token)), "EXPAND(0.7)");
        assert!(!token.expansion.is_none());
    }
    let expansion = run.pre.expansion(scale.expansion).unwrap();
    assert_eq!(expansion.macro_name, "EXPAND");
    assert_eq!(run.db.text(expansion.definition), "EXPAND");
    assert_eq!(
        expansion.definition.start as usize,
        text.find("EXPAND").unwrap()
    );
    assert_eq!(expansion.parent, ExpansionId::NONE);
}

#[test]
fn nested_expansions_form_a_chain() {
    let run = run("#define INNER 1\n#define OUTER INNER\nOUTER");
    run.assert_clean();
    let token = run.pre.tokens[0];
    let chain: Vec<_> = run
        .pre
        .expansion_chain(token.expansion)
        .map(|e| e.macro_name.as_str())
        .collect();
    assert_eq!(chain, vec!["INNER", "OUTER"]);
    assert_eq!(run.db.text(run.pre.site(&token)), "OUTER");
    assert_eq!(run.db.text(token.span), "1");
    // An argument's own macros are part of the call that used it.
    let run = common::run("#define N 5\n#define SQ(x) x x\nSQ(N)");
    for token in &run.pre.tokens {
        assert_eq!(run.db.text(run.pre.site(token)), "SQ(N)");
        let chain: Vec<_> = run
            .pre
            .expansion_chain(token.expansion)
            .map(|e| e.macro_name.as_str())
            .collect();
        assert_eq!(chain, vec!["N", "SQ"]);
    }
}

#[test]
fn command_line_defines() {
    let options = Options {
        defines: vec![
            ("FLAG".into(), None),
            ("SIZE".into(), Some("2.5".into())),
            ("TWICE(x)".into(), Some("x x".into())),
        ],
        ..Options::default()
    };
    let run = run_with("FLAG SIZE TWICE(3)", &options, &MemoryLoader::default());
    run.assert_clean();
    assert_eq!(run.text(), "1 2.5 3 3");
    let command_line = run.pre.tokens[0].span.file;
    assert_eq!(run.db.get(command_line).name, "<command line>");
    assert_eq!(run.db.text(run.pre.macros[1].directive), "#define SIZE 2.5");
    assert_eq!(run.db.text(run.pre.site(&run.pre.tokens[0])), "FLAG");
}

#[test]
fn command_line_image_file() {
    let options = Options {
        defines: vec![("IMAGEFILE".into(), Some("assets/testcard.img".into()))],
        ..Options::default()
    };
    let text = "#ifndef IMAGEFILE\n#define IMAGEFILE /usr/u/utah/img/mandrill.rle\n#endif\ntexture image IMAGEFILE map planar";
    let run = run_with(text, &options, &MemoryLoader::default());
    run.assert_clean();
    assert_eq!(run.text(), "texture image assets/testcard.img map planar");
    let file = run.pre.tokens[2];
    assert_eq!(file.kind, TokenKind::Filename);
    assert_eq!(run.db.get(file.span.file).name, "<command line>");
    assert_eq!(run.db.text(run.pre.site(&file)), "IMAGEFILE");
}

#[test]
fn bad_command_line_define_is_reported_in_its_file() {
    let options = Options {
        defines: vec![("1BAD".into(), None)],
        ..Options::default()
    };
    let run = run_with("sphere", &options, &MemoryLoader::default());
    let diagnostic = run.diagnostic("bad-define");
    assert_eq!(run.db.get(diagnostic.span.file).name, "<command line>");
    assert_eq!(run.text(), "sphere");
}

#[test]
fn stray_characters_in_a_macro_are_reported_at_use() {
    let run = run("#define BAD sphere @ 1\nBAD");
    let diagnostic = run.diagnostic("invalid-character");
    assert!(diagnostic.message.contains("`@`"), "{}", diagnostic.message);
    assert_eq!(run.db.text(diagnostic.related[0].span), "BAD");
    assert_eq!(run.text(), "sphere 1");
    let unused = common::run("#define BAD sphere @ 1\nsphere");
    unused.assert_clean();
}

#[test]
fn continuation_lines_in_a_body() {
    assert_eq!(clean("#define X(a) scale a \\\n a a\nX(1)"), "scale 1 1 1");
}
