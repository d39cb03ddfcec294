mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{run_file, MemoryLoader, Run};
use raykit_preprocessor::{DiskLoader, Limits, Options};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    fs::write(&path, text).unwrap();
    path
}

fn run_disk(root: &Path, options: &Options) -> Run {
    let text = fs::read_to_string(root).unwrap();
    run_file(
        &root.display().to_string(),
        Some(root.to_path_buf()),
        &text,
        options,
        &DiskLoader,
    )
}

fn run_memory(loader: &MemoryLoader, root: &str, options: &Options) -> Run {
    let text = String::from_utf8(loader.files[Path::new(root)].clone()).unwrap();
    run_file(root, Some(PathBuf::from(root)), &text, options, loader)
}

#[test]
fn quoted_includes_are_relative_to_the_including_file() {
    let dir = tempfile::tempdir().unwrap();
    let root = write(
        dir.path(),
        "scene.ray",
        "eyep 0 0 0\n#include \"parts/body.ray\"\nscreen 1 1\n",
    );
    write(
        dir.path(),
        "parts/body.ray",
        "#include \"shape.ray\"\n#include \"../top.ray\"\n",
    );
    write(dir.path(), "parts/shape.ray", "sphere 1 0 0 0\n");
    write(dir.path(), "top.ray", "light 1 point 0 0 5\n");
    let run = run_disk(&root, &Options::default());
    run.assert_clean();
    assert_eq!(
        run.text(),
        "eyep 0 0 0 sphere 1 0 0 0 light 1 point 0 0 5 screen 1 1"
    );
    assert_eq!(run.pre.includes.len(), 3);
    let body = run.pre.includes[0].resolved.unwrap();
    assert_eq!(
        run.db.get(body).path.as_deref(),
        Some(dir.path().join("parts/body.ray").as_path())
    );
    assert_eq!(run.pre.includes[0].requested, "parts/body.ray");
    assert_eq!(run.db.text(run.pre.includes[0].path_span), "parts/body.ray");
    assert_eq!(
        run.db.text(run.pre.includes[0].directive),
        "#include \"parts/body.ray\""
    );
    // `..` is resolved, so the file has one name.
    let top = run.pre.includes[2].resolved.unwrap();
    assert_eq!(
        run.db.get(top).path.as_deref(),
        Some(dir.path().join("top.ray").as_path())
    );
    assert_eq!(run.pre.included_from(top).unwrap().directive.file, body);
    assert!(run.pre.included_from(run.pre.tokens[0].span.file).is_none());
    // Every token lives in the file it was written in.
    let sphere = run
        .pre
        .tokens
        .iter()
        .find(|t| run.db.text(t.span) == "sphere")
        .unwrap();
    assert!(run.db.get(sphere.span.file).name.ends_with("shape.ray"));
}

#[test]
fn angle_includes_search_include_dirs_first() {
    let dir = tempfile::tempdir().unwrap();
    let root = write(
        dir.path(),
        "scene.ray",
        "#include <lib.ray>\n#include \"lib.ray\"\n#include <only-local.ray>\n",
    );
    write(dir.path(), "lib.ray", "local\n");
    write(dir.path(), "only-local.ray", "fallback\n");
    write(dir.path(), "inc/lib.ray", "library\n");
    let options = Options {
        include_dirs: vec![dir.path().join("inc")],
        ..Options::default()
    };
    let run = run_disk(&root, &options);
    run.assert_clean();
    assert_eq!(run.text(), "library local fallback");
}

#[test]
fn quoted_includes_fall_back_to_include_dirs() {
    let dir = tempfile::tempdir().unwrap();
    let root = write(dir.path(), "scene/scene.ray", "#include \"colors.ray\"\n");
    write(
        dir.path(),
        "shared/colors.ray",
        "surface red diffuse 1 0 0\n",
    );
    let options = Options {
        include_dirs: vec![dir.path().join("nothing-here"), dir.path().join("shared")],
        ..Options::default()
    };
    let run = run_disk(&root, &options);
    run.assert_clean();
    assert_eq!(run.text(), "surface red diffuse 1 0 0");
}

#[test]
fn include_named_by_a_macro() {
    let loader = MemoryLoader::default()
        .with(
            "/s/scene.ray",
            "#define PART \"part.ray\"\n#define LIB <lib.ray>\n#include PART\n#include LIB\n",
        )
        .with("/s/part.ray", "cone\n")
        .with("/lib/lib.ray", "disc\n");
    let options = Options {
        include_dirs: vec![PathBuf::from("/lib")],
        ..Options::default()
    };
    let run = run_memory(&loader, "/s/scene.ray", &options);
    run.assert_clean();
    assert_eq!(run.text(), "cone disc");
    assert_eq!(run.db.text(run.pre.includes[0].path_span), "PART");
}

#[test]
fn missing_include_lists_where_it_looked() {
    let loader = MemoryLoader::default().with("/s/scene.ray", "#include \"gone.ray\"\nsphere\n");
    let options = Options {
        include_dirs: vec![PathBuf::from("/inc")],
        ..Options::default()
    };
    let run = run_memory(&loader, "/s/scene.ray", &options);
    let diagnostic = run.diagnostic("include-not-found");
    assert_eq!(run.db.text(diagnostic.span), "gone.ray");
    assert!(diagnostic.message.contains("`gone.ray`"));
    assert_eq!(
        diagnostic.notes,
        vec!["looked for /s/gone.ray", "looked for /inc/gone.ray"]
    );
    assert_eq!(run.pre.includes[0].resolved, None);
    assert_eq!(run.text(), "sphere");
}

#[test]
fn include_syntax_errors() {
    for text in [
        "#include\n",
        "#include \"open\n",
        "#include <open\n",
        "#include sphere\n",
        "#include \"\"\n",
    ] {
        let loader = MemoryLoader::default().with("/s/scene.ray", text);
        let run = run_memory(&loader, "/s/scene.ray", &Options::default());
        assert_eq!(run.error_codes(), vec!["include-syntax"], "{text}");
    }
}

#[test]
fn self_include_is_a_cycle() {
    let loader = MemoryLoader::default().with("/s/a.ray", "sphere\n#include \"a.ray\"\ncone\n");
    let run = run_memory(&loader, "/s/a.ray", &Options::default());
    assert_eq!(run.error_codes(), vec!["include-cycle"]);
    assert_eq!(
        run.pre.diagnostics[0].message,
        "`/s/a.ray` includes itself: /s/a.ray → /s/a.ray"
    );
    assert_eq!(run.text(), "sphere cone");
}

#[test]
fn mutual_includes_are_a_cycle() {
    let loader = MemoryLoader::default()
        .with("/s/a.ray", "#include \"b.ray\"\na\n")
        .with("/s/b.ray", "b\n#include \"./a.ray\"\n");
    let run = run_memory(&loader, "/s/a.ray", &Options::default());
    assert_eq!(run.error_codes(), vec!["include-cycle"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert!(
        diagnostic
            .message
            .contains("/s/a.ray → /s/b.ray → /s/a.ray"),
        "{}",
        diagnostic.message
    );
    // Reported in b.ray, with the chain that led there.
    assert_eq!(run.db.get(diagnostic.span.file).name, "/s/b.ray");
    assert_eq!(diagnostic.notes.last().unwrap(), "included from /s/a.ray:1");
    assert_eq!(run.text(), "b a");
}

#[test]
fn guarded_mutual_includes_are_fine() {
    let loader = MemoryLoader::default()
        .with(
            "/s/a.ray",
            "#ifndef A\n#define A\n#include \"b.ray\"\na\n#endif\n",
        )
        .with(
            "/s/b.ray",
            "#if !defined(B)\n#define B\n#include \"a.ray\"\nb\n#endif\n",
        );
    let run = run_memory(&loader, "/s/a.ray", &Options::default());
    run.assert_clean();
    assert_eq!(run.text(), "b a");
}

#[test]
fn deep_include_chain_hits_the_limit() {
    let mut loader = MemoryLoader::default();
    for i in 0..1000 {
        loader = loader.with(
            &format!("/d/f{i}.ray"),
            &format!("#include \"f{}.ray\"\nsphere {i}\n", i + 1),
        );
    }
    let run = run_memory(&loader, "/d/f0.ray", &Options::default());
    assert_eq!(run.error_codes(), vec!["include-depth"]);
    let diagnostic = &run.pre.diagnostics[0];
    assert!(diagnostic.message.contains("64"), "{}", diagnostic.message);
    assert!(diagnostic.message.contains("the include-depth limit"));
    assert_eq!(diagnostic.notes.len(), 64);
    assert_eq!(run.pre.tokens.len(), 2 * 65);
    let small = Options {
        limits: Limits {
            max_include_depth: 3,
            ..Limits::default()
        },
        ..Options::default()
    };
    let run = run_memory(&loader, "/d/f0.ray", &small);
    assert_eq!(run.error_codes(), vec!["include-depth"]);
    assert_eq!(run.text(), "sphere 3 sphere 2 sphere 1 sphere 0");
}

#[test]
fn diagnostics_in_includes_name_the_chain() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "eyep 0 0 0\n\n#include \"mid.ray\"\n")
        .with("/s/mid.ray", "/* mid */\n#include \"deep.ray\"\n")
        .with("/s/deep.ray", "sphere @\n#define F(x) x\nF(1, 2)\n");
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    assert_eq!(
        run.error_codes(),
        vec!["invalid-character", "macro-arguments"]
    );
    for diagnostic in &run.pre.diagnostics {
        assert_eq!(run.db.get(diagnostic.span.file).name, "/s/deep.ray");
        assert_eq!(
            diagnostic.notes[diagnostic.notes.len() - 2..],
            ["included from /s/mid.ray:2", "included from /s/scene.ray:3"]
        );
        let included_here = diagnostic
            .related
            .iter()
            .find(|l| l.message == "included here")
            .unwrap();
        assert_eq!(run.db.text(included_here.span), "#include \"deep.ray\"");
    }
    assert_eq!(run.db.text(run.pre.diagnostics[0].span), "@");
}

#[test]
fn macro_from_a_header_maps_to_the_header() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "#include \"defs.ray\"\nBALL\n")
        .with("/s/defs.ray", "#define BALL sphere 1 0 0 0\n");
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    run.assert_clean();
    let sphere = run.pre.tokens[0];
    assert_eq!(run.db.get(sphere.span.file).name, "/s/defs.ray");
    let site = run.pre.site(&sphere);
    assert_eq!(run.db.get(site.file).name, "/s/scene.ray");
    assert_eq!(run.db.text(site), "BALL");
}

#[test]
fn unterminated_comment_in_an_include_ends_only_that_file() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "#include \"part.ray\"\ncone\n")
        .with("/s/part.ray", "sphere /* oops\n");
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    assert_eq!(run.error_codes(), vec!["unterminated-comment"]);
    assert_eq!(
        run.pre.diagnostics[0].notes,
        vec![
            "rayshade itself hangs on an unterminated comment",
            "included from /s/scene.ray:1"
        ]
    );
    assert_eq!(run.text(), "sphere cone");
}

#[test]
fn conditionals_must_balance_within_a_file() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "#if 1\n#include \"part.ray\"\n#endif\n")
        .with("/s/part.ray", "#endif\n#if 1\n");
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    assert_eq!(
        run.error_codes(),
        vec!["unmatched-conditional", "unterminated-conditional"]
    );
}

#[test]
fn invalid_utf8_is_a_warning_per_run() {
    let mut loader = MemoryLoader::default().with("/s/scene.ray", "#include \"latin1.ray\"\n");
    loader.files.insert(
        PathBuf::from("/s/latin1.ray"),
        b"/* caf\xe9 */ sphere \xe9\xe8 1\n".to_vec(),
    );
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    assert_eq!(run.codes(), vec!["invalid-utf8", "invalid-utf8"]);
    assert!(!run.pre.has_errors());
    assert_eq!(
        run.pre.diagnostics[0].message,
        "byte 0xE9 is not UTF-8 (a Latin-1 file?); read as `?`"
    );
    assert_eq!(
        run.pre.diagnostics[1].message,
        "bytes 0xE9 0xE8 are not UTF-8 (a Latin-1 file?); read as `??`"
    );
    assert_eq!(run.pre.diagnostics[1].span.len(), 2);
    assert_eq!(run.text(), "sphere 1");
}

#[test]
fn invalid_utf8_in_the_root() {
    let mut db = raykit_span::SourceDb::new();
    let root = db.add(raykit_span::SourceFile::from_bytes(
        "root.ray",
        None,
        b"sphere\xff 1".to_vec(),
    ));
    let pre = raykit_preprocessor::preprocess(
        &mut db,
        root,
        &Options::default(),
        &MemoryLoader::default(),
    );
    let codes: Vec<_> = pre.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, vec!["invalid-utf8"]);
}

#[test]
fn oversized_files_are_refused() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "#include \"big.ray\"\nsphere\n")
        .with("/s/big.ray", &"cone ".repeat(100));
    let options = Options {
        limits: Limits {
            max_file_size: 100,
            ..Limits::default()
        },
        ..Options::default()
    };
    let run = run_memory(&loader, "/s/scene.ray", &options);
    assert_eq!(run.error_codes(), vec!["file-too-large"]);
    assert!(run.pre.diagnostics[0]
        .message
        .contains("the file-size limit"));
    assert_eq!(run.text(), "sphere");
    let tiny = Options {
        limits: Limits {
            max_file_size: 5,
            ..Limits::default()
        },
        ..Options::default()
    };
    let run = run_memory(&loader, "/s/scene.ray", &tiny);
    assert_eq!(run.error_codes(), vec!["file-too-large"]);
    assert!(run.pre.tokens.is_empty());
}

#[test]
fn disk_loader_refuses_large_files_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let root = write(dir.path(), "scene.ray", "#include \"big.ray\"\n");
    write(dir.path(), "big.ray", &"x".repeat(1000));
    let options = Options {
        limits: Limits {
            max_file_size: 999,
            ..Limits::default()
        },
        ..Options::default()
    };
    let run = run_disk(&root, &options);
    assert_eq!(run.error_codes(), vec!["file-too-large"]);
    // Never read, so never added.
    assert_eq!(run.db.len(), 1);
}

#[test]
fn a_header_included_twice_is_read_once() {
    let loader = MemoryLoader::default()
        .with("/s/scene.ray", "#include \"p.ray\"\n#include \"p.ray\"\n")
        .with("/s/p.ray", "sphere\n");
    let run = run_memory(&loader, "/s/scene.ray", &Options::default());
    run.assert_clean();
    assert_eq!(run.text(), "sphere sphere");
    assert_eq!(run.db.len(), 2);
    assert_eq!(run.pre.includes[0].resolved, run.pre.includes[1].resolved);
}

/// A device, a pipe or a folder would never end, block or fail late:
/// `#include "/dev/zero"` read on until memory ran out.
#[test]
fn only_regular_files_are_included() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.ray");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let root = write(
        dir.path(),
        "scene.ray",
        &format!(
            "#include \"/dev/zero\"\n#include \"{}\"\n#include \"{}\"\nsphere 1 0 0 0\n",
            fifo.display(),
            dir.path().display()
        ),
    );
    let run = run_disk(&root, &Options::default());
    assert_eq!(
        run.error_codes(),
        [
            "include-unreadable",
            "include-unreadable",
            "include-unreadable"
        ]
    );
    for diagnostic in &run.pre.diagnostics {
        assert!(
            diagnostic.message.contains("it is not a regular file"),
            "{diagnostic:?}"
        );
    }
    assert_eq!(run.text(), "sphere 1 0 0 0");
}

/// A file that grows past the limit while it is read is cut off one byte
/// past it, so the refusal holds without reading it whole.
#[test]
fn the_disk_loader_reads_one_byte_past_the_limit() {
    use raykit_preprocessor::FileLoader;
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "big.ray", &"x".repeat(1000));
    assert_eq!(DiskLoader.load_at_most(&path, 10).unwrap().len(), 11);
    assert_eq!(DiskLoader.load(&path).unwrap().len(), 1000);
}
