//! `raykit check`: find the scenes, analyse and lint each (in parallel),
//! print every finding in the chosen format, sum up.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use raykit_analysis::{analyze, Analysis, DiskLoader};
use raykit_diagnostics::{Diagnostic, Renderer};
use raykit_settings::Workspace;
use rayon::prelude::*;

use crate::report::{self, FileFindings, Finding, Summary};
use crate::PreprocessArgs;

#[derive(Args)]
pub struct CheckArgs {
    /// Scene files and folders (searched for `*.ray`); `-` for standard
    /// input. Default: the current folder.
    pub paths: Vec<PathBuf>,
    /// The file standard input stands for: named in reports, and where its
    /// includes, data files and raykit.toml are looked for.
    #[arg(long, value_name = "NAME")]
    pub stdin_filename: Option<PathBuf>,
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
    /// Evaluate animated values at this frame.
    #[arg(long, default_value_t = 0)]
    pub frame: u32,
    /// Colour the reports: auto (when writing to a terminal), always or never.
    #[arg(long, default_value = "auto", value_parser = ["auto", "always", "never"])]
    pub color: String,
    /// How to print findings: human (annotated source), json (see the
    /// README for its schema), sarif (SARIF 2.1.0) or github (workflow
    /// annotations).
    #[arg(long, default_value = "human", value_parser = ["human", "json", "sarif", "github"])]
    pub format: String,
    /// Apply every safe fix in place and report what changed.
    #[arg(long)]
    pub fix: bool,
    /// Make warnings count as errors for the exit code.
    #[arg(long, value_name = "warnings", value_parser = ["warnings"])]
    pub deny: Vec<String>,
    /// Exit with 0 even when errors are found (2 still means trouble).
    #[arg(long)]
    pub exit_zero: bool,
    /// Print the findings and nothing else: no summary line.
    #[arg(long, short)]
    pub quiet: bool,
    /// Instead of each finding, how many of each rule there are.
    #[arg(long)]
    pub statistics: bool,
}

/// What every scene of one `raykit check` is checked with.
struct CheckRun<'a> {
    workspace: Workspace,
    fix: bool,
    format: Format,
    color: bool,
    /// Checking one scene: its memory is left to the process's end.
    leak: bool,
    stdin_filename: Option<&'a Path>,
}

/// Exit codes: 0 no errors, 1 errors found, 2 a file could not be read,
/// a configuration was wrong, or the arguments were.
const EXIT_FINDINGS: u8 = 1;
const EXIT_TROUBLE: u8 = 2;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Format {
    Human,
    Json,
    Sarif,
    Github,
}

enum Input {
    /// Read when it is checked, with the limits of the configuration
    /// that applies to the current folder.
    Stdin,
    File(PathBuf),
    /// Found in a folder: checked through the files that include it, if
    /// any does, rather than on its own.
    Found(PathBuf),
}

/// What checking one file produced.
#[derive(Default)]
struct Outcome {
    /// The human report, or the GitHub annotations.
    text: String,
    findings: Option<FileFindings>,
    /// Problems that stop the check of this file (unreadable, bad config).
    trouble: Vec<String>,
    /// What `--fix` changed, one line each.
    fixed: Vec<String>,
}

pub fn run(args: &CheckArgs) -> ExitCode {
    let format = match args.format.as_str() {
        "json" => Format::Json,
        "sarif" => Format::Sarif,
        "github" => Format::Github,
        _ => Format::Human,
    };
    let color = format == Format::Human
        && match args.color.as_str() {
            "always" => true,
            "never" => false,
            _ => std::io::stdout().is_terminal() && !crate::no_color(),
        };
    if args.fix {
        crate::files::hold_interrupts_during_writes();
    }
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths.clone()
    };
    let (inputs, mut trouble) = collect_inputs(&paths, args.fix);
    let workspace = Workspace::new(args.preprocess.overrides(args.frame));
    let inputs = without_fragments(inputs, &workspace);
    let run = CheckRun {
        workspace,
        fix: args.fix,
        format,
        color,
        // With one scene the process ends right after it: freeing a large
        // scene piece by piece would only delay the exit.
        leak: inputs.len() == 1,
        stdin_filename: args.stdin_filename.as_deref(),
    };
    let leak = run.leak;
    let check = |input| check_one(input, &run);
    // One scene is checked on this thread: there is nothing to share out,
    // and the pool's threads would only take memory and time to start.
    let outcomes: Vec<Outcome> = if leak {
        inputs.into_iter().map(check).collect()
    } else {
        inputs.into_par_iter().map(check).collect()
    };

    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut summary = Summary::default();
    let mut files = Vec::new();
    for outcome in outcomes {
        // A broken raykit.toml stops every scene under it: say so once.
        for problem in outcome.trouble {
            if !trouble.contains(&problem) {
                trouble.push(problem);
            }
        }
        for line in &outcome.fixed {
            if format == Format::Human {
                let _ = writeln!(out, "{line}");
            } else {
                eprintln!("{line}");
            }
        }
        if !args.statistics {
            let _ = write!(out, "{}", outcome.text);
        }
        if let Some(found) = outcome.findings {
            // An unreadable file is listed, with its error, but not counted
            // as checked.
            if found.error.is_none() {
                summary.files += 1;
            }
            for finding in &found.findings {
                match finding.severity {
                    "error" => summary.errors += 1,
                    "warning" => summary.warnings += 1,
                    "info" => summary.infos += 1,
                    _ => summary.hints += 1,
                }
            }
            files.push(found);
        }
    }
    for problem in &trouble {
        eprintln!("error: {}", problem.trim_end());
    }
    if args.statistics {
        let _ = write!(out, "{}", statistics(&files));
    }
    let line = summary_line(&summary);
    match format {
        Format::Human | Format::Github => {
            if !args.quiet {
                let _ = writeln!(out, "{line}");
            }
        }
        Format::Json => {
            let _ = write!(out, "{}", report::json(&files, &summary));
            if !args.quiet {
                eprintln!("{line}");
            }
        }
        Format::Sarif => {
            let _ = write!(out, "{}", report::sarif(&files));
            if !args.quiet {
                eprintln!("{line}");
            }
        }
    }
    let deny_warnings = args.deny.iter().any(|d| d == "warnings");
    if !trouble.is_empty() {
        ExitCode::from(EXIT_TROUBLE)
    } else if args.exit_zero {
        ExitCode::SUCCESS
    } else if summary.errors > 0 || (deny_warnings && summary.warnings > 0) {
        ExitCode::from(EXIT_FINDINGS)
    } else {
        ExitCode::SUCCESS
    }
}

/// The inputs less the files found in a folder that another input includes
/// (a fragment such as `materials.ray`): they are checked through the
/// files that include them, where their names mean something. A file
/// named on the command line is always checked.
fn without_fragments(inputs: Vec<Input>, workspace: &Workspace) -> Vec<Input> {
    if !inputs.iter().any(|input| matches!(input, Input::Found(_))) {
        return inputs;
    }
    let included: std::collections::HashSet<PathBuf> = inputs
        .par_iter()
        .filter_map(|input| match input {
            Input::File(path) | Input::Found(path) => Some(path),
            Input::Stdin => None,
        })
        .flat_map_iter(|path| included_by(path, workspace))
        .collect();
    inputs
        .into_iter()
        .filter(|input| match input {
            Input::Found(path) => path
                .canonicalize()
                .map_or(true, |path| !included.contains(&path)),
            _ => true,
        })
        .collect()
}

/// The files the scene at `path` includes, found as its check finds them.
fn included_by(path: &Path, workspace: &Workspace) -> Vec<PathBuf> {
    match workspace.for_scene(path) {
        Ok(settings) => {
            raykit_analysis::included_files(path, &settings.analysis.preprocess, &DiskLoader)
        }
        Err(_) => Vec::new(),
    }
}

/// The scenes named: files as given, folders searched for `*.ray` (hidden
/// folders skipped), `-` read from standard input once.
fn collect_inputs(paths: &[PathBuf], fix: bool) -> (Vec<Input>, Vec<String>) {
    let mut inputs = Vec::new();
    let mut trouble = Vec::new();
    for path in paths {
        if path.as_os_str() == "-" {
            if fix {
                trouble.push("--fix cannot change standard input in place".to_owned());
                continue;
            }
            inputs.push(Input::Stdin);
        } else if path.is_dir() {
            let walk = walkdir::WalkDir::new(path)
                .sort_by_file_name()
                .into_iter()
                .filter_entry(|entry| {
                    entry.depth() == 0 || !entry.file_name().to_string_lossy().starts_with('.')
                });
            for entry in walk {
                match entry {
                    Ok(entry)
                        if entry.file_type().is_file()
                            && entry.path().extension().is_some_and(|ext| ext == "ray") =>
                    {
                        inputs.push(Input::Found(entry.into_path()))
                    }
                    Ok(_) => {}
                    Err(err) => trouble.push(format!("cannot read {}: {err}", path.display())),
                }
            }
        } else {
            inputs.push(Input::File(path.clone()));
        }
    }
    (inputs, trouble)
}

fn check_one(input: Input, run: &CheckRun<'_>) -> Outcome {
    let CheckRun {
        ref workspace,
        fix,
        format,
        color,
        leak,
        ..
    } = *run;
    let mut outcome = Outcome::default();
    let (name, path, stdin) = match input {
        Input::Stdin => {
            let (name, located) = crate::files::stdin_location(run.stdin_filename);
            (name, located, true)
        }
        Input::File(path) | Input::Found(path) => (path.display().to_string(), Some(path), false),
    };
    let loaded = match &path {
        Some(path) => workspace.for_scene(path),
        None => Ok(workspace.defaults()),
    };
    let settings = match &loaded {
        Ok(settings) if settings.lint_problems.is_empty() => settings,
        Ok(settings) => {
            outcome
                .trouble
                .extend(settings.lint_problems.iter().cloned());
            return outcome;
        }
        Err(problem) => {
            outcome.trouble.push(problem.clone());
            return outcome;
        }
    };
    let mut options = settings.analysis.clone();
    options.keep_syntax = false;
    let limit = options.preprocess.limits.max_file_size;
    let bytes = match (stdin, &path) {
        (true, _) => crate::files::read_stdin(limit),
        (false, Some(file)) => crate::files::read_scene(file, limit),
        (false, None) => return outcome,
    };
    let mut analysis = match bytes {
        Ok(bytes) => analyze(&name, path.clone(), bytes, &options, &DiskLoader),
        Err(problem) => {
            outcome.findings = Some(FileFindings {
                path: name,
                findings: Vec::new(),
                error: Some(problem.clone()),
            });
            outcome.trouble.push(problem);
            return outcome;
        }
    };
    // Standard input is not a file to fix in place.
    let path = path.filter(|_| !stdin);
    let mut findings = raykit_lint::lint(&analysis, &settings.lint);
    if fix {
        if let (Some(path), Some((fixed, changes))) =
            (&path, apply_safe_fixes(&analysis, &findings))
        {
            if let Err(err) = crate::files::write_atomically(path, &fixed) {
                outcome
                    .trouble
                    .push(format!("cannot write {}: {err}", path.display()));
                return outcome;
            }
            outcome.fixed = changes
                .into_iter()
                .map(|change| format!("fixed {name}: {change}"))
                .collect();
            analysis = analyze(&name, Some(path.clone()), fixed, &options, &DiskLoader);
            findings = raykit_lint::lint(&analysis, &settings.lint);
        }
    }
    match format {
        Format::Human => {
            let mut renderer = Renderer::new(&analysis.db, color);
            for diagnostic in &findings {
                outcome.text.push_str(&renderer.render(diagnostic));
            }
        }
        Format::Json | Format::Sarif | Format::Github => {}
    }
    let found = FileFindings {
        error: None,
        path: name,
        findings: findings
            .iter()
            .map(|d| Finding::new(&analysis.db, d))
            .collect(),
    };
    if format == Format::Github {
        outcome.text = report::github(std::slice::from_ref(&found));
    }
    outcome.findings = Some(found);
    if leak {
        std::mem::forget(analysis);
    }
    outcome
}

/// The file with every safe fix in it applied, and a line for each fix;
/// `None` when there is none. A fix that overlaps one already taken, or
/// edits another file, is left for the next run.
fn apply_safe_fixes(
    analysis: &Analysis,
    findings: &[Diagnostic],
) -> Option<(Vec<u8>, Vec<String>)> {
    let root = analysis.root;
    let mut taken: Vec<(u32, u32, &str)> = Vec::new();
    let mut changes = Vec::new();
    for diagnostic in findings {
        for fix in diagnostic.fixes.iter().filter(|fix| fix.safe) {
            let in_root = fix.edits.iter().all(|edit| edit.span.file == root);
            let overlaps = fix.edits.iter().any(|edit| {
                taken.iter().any(|&(start, end, _)| {
                    edit.span.start < end && start < edit.span.end
                        || (edit.span.start == start && edit.span.end == end)
                })
            });
            if !in_root || overlaps {
                continue;
            }
            taken.extend(
                fix.edits
                    .iter()
                    .map(|e| (e.span.start, e.span.end, e.replacement.as_str())),
            );
            changes.push(format!("{} ({})", fix.title, diagnostic.code));
            break;
        }
    }
    if taken.is_empty() {
        return None;
    }
    // The original bytes keep any invalid UTF-8 as it was; each replaced
    // byte is one byte in the text too, so the offsets hold.
    let original = analysis.db.get(root).original_bytes();
    let mut bytes = original.clone();
    taken.sort_by_key(|&(start, end, _)| std::cmp::Reverse((start, end)));
    for (start, end, replacement) in taken {
        bytes.splice(start as usize..end as usize, replacement.bytes());
    }
    // Fixes that put back what is there change nothing: the file is not
    // written.
    (bytes != original).then_some((bytes, changes))
}

fn summary_line(summary: &Summary) -> String {
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    let mut counts = vec![
        plural(summary.errors, "error"),
        plural(summary.warnings, "warning"),
    ];
    if summary.infos > 0 {
        counts.push(plural(summary.infos, "info"));
    }
    if summary.hints > 0 {
        counts.push(plural(summary.hints, "hint"));
    }
    format!("{} in {}", counts.join(", "), plural(summary.files, "file"))
}

/// How many findings of each rule (or other code) there are, most first:
/// `   3  RK204  unused-surface`.
fn statistics(files: &[FileFindings]) -> String {
    let mut counts: Vec<(usize, &str, &str)> = Vec::new();
    for finding in files.iter().flat_map(|file| &file.findings) {
        let rule = finding.rule.unwrap_or("");
        match counts.iter_mut().find(|(_, _, code)| *code == finding.code) {
            Some((count, _, _)) => *count += 1,
            None => counts.push((1, rule, finding.code)),
        }
    }
    counts.sort_by(|a, b| b.0.cmp(&a.0).then(a.2.cmp(b.2)));
    counts
        .iter()
        .map(|(count, rule, code)| format!("{count:>5}  {rule:<6} {code}\n"))
        .collect()
}
