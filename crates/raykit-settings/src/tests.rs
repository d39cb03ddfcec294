use super::*;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn overrides_come_after_the_files_own_settings() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "raykit.toml",
        "[preprocessor]\ninclude-dirs = [\"lib\"]\ndefines = [\"A=1\"]\n",
    );
    let workspace = Workspace::new(Overrides {
        include_dirs: vec![PathBuf::from("/more")],
        defines: vec!["B".into()],
        frame: Some(7),
        convention: Some(Convention::Guide),
    });
    let loaded = workspace.for_scene(&dir.path().join("scene.ray"));
    let settings = loaded.as_ref().unwrap();
    let preprocess = &settings.analysis.preprocess;
    assert_eq!(
        preprocess.include_dirs,
        [dir.path().join("lib"), PathBuf::from("/more")]
    );
    assert_eq!(
        preprocess.defines,
        [("A".into(), Some("1".into())), ("B".into(), None)]
    );
    assert_eq!(settings.analysis.build.frame, 7);
    assert_eq!(settings.analysis.build.convention, Convention::Guide);
    // The linter looks for data files where includes are looked for.
    assert_eq!(settings.lint.include_dirs, preprocess.include_dirs);
    let scene = dir.path().join("scene.ray");
    assert_eq!(
        settings.data_search(Some(&scene)).dirs(),
        [
            dir.path().to_path_buf(),
            dir.path().join("lib"),
            PathBuf::from("/more")
        ]
    );
}

#[test]
fn a_file_is_read_once_until_it_is_forgotten() {
    let dir = tempfile::tempdir().unwrap();
    let config = write(dir.path(), "raykit.toml", "[format]\nindent-width = 2\n");
    let workspace = Workspace::default();
    let scene = dir.path().join("a.ray");
    let indent = |workspace: &Workspace| {
        let loaded = workspace.for_scene(&scene);
        loaded.as_ref().unwrap().format.indent.clone()
    };
    assert_eq!(indent(&workspace), raykit_fmt::Indent::Spaces(2));
    write(dir.path(), "raykit.toml", "[format]\nindent-width = 8\n");
    assert_eq!(indent(&workspace), raykit_fmt::Indent::Spaces(2));
    workspace.forget(&config);
    assert_eq!(indent(&workspace), raykit_fmt::Indent::Spaces(8));
    // New overrides make every file's settings again.
    write(dir.path(), "raykit.toml", "[format]\nindent-width = 3\n");
    workspace.set_overrides(Overrides {
        frame: Some(2),
        ..Overrides::default()
    });
    assert_eq!(indent(&workspace), raykit_fmt::Indent::Spaces(3));
}

#[test]
fn a_broken_file_is_an_error_and_a_broken_lint_table_the_default_rules() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "bad/raykit.toml", "[format\n");
    let workspace = Workspace::default();
    let loaded = workspace.for_scene(&dir.path().join("bad/a.ray"));
    let error = loaded.as_ref().unwrap_err();
    assert!(error.contains("raykit.toml"), "{error}");
    write(
        dir.path(),
        "lint/raykit.toml",
        "[lint]\nignore = [\"no-such-rule\"]\n[limits]\nnesting-depth = 9\n",
    );
    let loaded = workspace.for_scene(&dir.path().join("lint/a.ray"));
    let settings = loaded.as_ref().unwrap();
    assert_eq!(
        settings.lint_problems.len(),
        1,
        "{:?}",
        settings.lint_problems
    );
    assert!(settings.lint_problems[0].contains("no-such-rule"));
    // The rest of the file still counts.
    assert_eq!(settings.analysis.build.max_nesting, 9);
}

#[test]
fn an_editors_format_options_count_where_the_file_is_silent() {
    let editor = FormatOptions {
        indent: raykit_fmt::Indent::Spaces(3),
    };
    let silent = Settings::new(LoadedConfig::default(), &Overrides::default());
    assert_eq!(silent.format_with(Some(editor.clone())), editor);
    assert_eq!(silent.format_with(None), FormatOptions::default());
    let mut config = LoadedConfig::default();
    config.config.format.use_tabs = Some(true);
    let speaks = Settings::new(config, &Overrides::default());
    assert_eq!(
        speaks.format_with(Some(editor)).indent,
        raykit_fmt::Indent::Tab
    );
}
