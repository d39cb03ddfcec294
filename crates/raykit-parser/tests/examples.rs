//! Every scene that ships with rayshade 4.0 parses without a syntax error.

use std::path::{Path, PathBuf};

use raykit_parser::{ast, parse};
use raykit_preprocessor::{preprocess, DiskLoader, FileLoader, Options};
use raykit_span::{SourceDb, SourceFile};

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenes/rayshade4-examples")
}

fn count_instances(items: &[ast::Item]) -> usize {
    items
        .iter()
        .map(|item| match &item.kind {
            ast::ItemKind::Instance(instance) => count_in(instance),
            ast::ItemKind::NameDef(definition) => count_in(&definition.instance),
            _ => 0,
        })
        .sum()
}

fn count_in(instance: &ast::Instance) -> usize {
    1 + match &instance.object.kind {
        ast::ObjectKind::Aggregate(aggregate) => count_instances(&aggregate.items),
        _ => 0,
    }
}

#[test]
fn every_example_parses_cleanly() {
    let dir = examples_dir();
    let Ok(entries) = std::fs::read_dir(&dir) else {
        panic!("the rayshade examples are expected at {}", dir.display());
    };
    let mut checked = 0;
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if !name.ends_with(".ray") {
            continue;
        }
        let mut db = SourceDb::new();
        let bytes = DiskLoader.load(&path).unwrap();
        let root = db.add(SourceFile::from_bytes(
            name.clone(),
            Some(path.clone()),
            bytes,
        ));
        let pre = preprocess(&mut db, root, &Options::default(), &DiskLoader);
        let parsed = parse(&pre, &db, root);
        let messages: Vec<_> = parsed
            .diagnostics
            .iter()
            .map(|d| (d.message.clone(), db.text(d.span).to_owned()))
            .collect();
        assert!(messages.is_empty(), "{name}: {messages:#?}");
        assert!(
            count_instances(&parsed.file.items) > 0 || name.ends_with(".def.ray"),
            "{name} has objects"
        );
        checked += 1;
    }
    assert_eq!(
        checked, 14,
        "the 14 scene files (the 15th example file is planet.map)"
    );
}
