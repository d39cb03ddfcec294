//! `raykit fmt`: format scene files in place, check that they are
//! formatted, or show the diff. The style and its guarantees are
//! raykit-fmt's; this is files, options and exit codes.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use raykit_analysis::DiskLoader;
use raykit_fmt::format_file;
use raykit_span::SourceFile;

#[derive(Args)]
pub struct FmtArgs {
    /// Scene files or folders (searched for `.ray` files); `-` formats
    /// standard input to standard output. Default: the current folder.
    pub paths: Vec<PathBuf>,
    /// Write nothing: list the files that would change, exit with 1 if any.
    #[arg(long)]
    pub check: bool,
    /// Write nothing: print a unified diff of what would change.
    #[arg(long)]
    pub diff: bool,
    /// Format only the items this range touches, written as ruff writes
    /// it: START_LINE:START_COL-END_LINE:END_COL, 1-based, the end
    /// exclusive, columns counting characters; columns may be left out
    /// (`3-7`), and so may either end (`3`, `-7`). One file only.
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<LineRange>,
}

/// A position as `--range` writes it: a 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineCol {
    line: usize,
    column: usize,
}

/// `--range`: from a position (the start when `None`) to one before
/// another (the end when `None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineRange {
    start: Option<LineCol>,
    end: Option<LineCol>,
}

fn parse_range(text: &str) -> Result<LineRange, String> {
    let position = |part: &str| -> Result<Option<LineCol>, String> {
        if part.is_empty() {
            return Ok(None);
        }
        let (line, column) = part.split_once(':').unwrap_or((part, "1"));
        let number = |n: &str| match n.trim().parse::<usize>() {
            Ok(n) if n > 0 => Ok(n),
            _ => Err(format!(
                "`{text}` is not START_LINE:START_COL-END_LINE:END_COL (1-based)"
            )),
        };
        Ok(Some(LineCol {
            line: number(line)?,
            column: number(column)?,
        }))
    };
    let (start, end) = text.split_once('-').unwrap_or((text, ""));
    Ok(LineRange {
        start: position(start)?,
        end: position(end)?,
    })
}

impl LineRange {
    /// The byte offsets of the range in `text`; a position past a line's
    /// end is its end, past the last line the text's end.
    fn offsets(&self, text: &str) -> std::ops::Range<usize> {
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(at, _)| at + 1))
            .collect();
        let offset = |at: LineCol| {
            let Some(&start) = line_starts.get(at.line - 1) else {
                return text.len();
            };
            let line = text[start..].split('\n').next().unwrap_or("");
            let line = line.strip_suffix('\r').unwrap_or(line);
            let within: usize = line.chars().take(at.column - 1).map(char::len_utf8).sum();
            start + within
        };
        let start = self.start.map_or(0, offset);
        let end = self.end.map_or(text.len(), offset);
        start.min(end)..end.max(start)
    }
}

/// Exit codes: 0 all formatted (or written), 1 `--check`/`--diff` found a
/// file to change, 2 a file could not be read or written.
const EXIT_WOULD_CHANGE: u8 = 1;
const EXIT_TROUBLE: u8 = 2;

/// What became of one file.
enum Outcome {
    Unchanged,
    Changed,
}

pub fn run(args: &FmtArgs) -> ExitCode {
    if !args.check && !args.diff {
        crate::files::hold_interrupts_during_writes();
    }
    let paths = if args.paths.is_empty() {
        vec![PathBuf::from(".")]
    } else {
        args.paths.clone()
    };
    if args.range.is_some() && (paths.len() != 1 || paths[0].is_dir()) {
        eprintln!("error: --range formats one file (or standard input) at a time");
        return ExitCode::from(EXIT_TROUBLE);
    }
    let mut changed = 0usize;
    let mut trouble = false;
    for path in paths {
        let files = if path.is_dir() {
            scenes_under(&path)
        } else {
            vec![path]
        };
        for file in files {
            match format_one(&file, args) {
                Ok(Outcome::Changed) => changed += 1,
                Ok(Outcome::Unchanged) => {}
                Err(message) => {
                    eprintln!("error: {message}");
                    trouble = true;
                }
            }
        }
    }
    let dry_run = args.check || args.diff;
    if trouble {
        ExitCode::from(EXIT_TROUBLE)
    } else if dry_run && changed > 0 {
        ExitCode::from(EXIT_WOULD_CHANGE)
    } else {
        ExitCode::SUCCESS
    }
}

/// The `.ray` files under `dir`, in name order, hidden folders skipped.
fn scenes_under(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = walkdir::WalkDir::new(dir)
        .sort_by_file_name()
        .into_iter()
        .filter_entry(|entry| {
            entry.depth() == 0 || !entry.file_name().to_string_lossy().starts_with('.')
        })
        .filter_map(Result::ok)
        .filter(|entry| entry.file_type().is_file())
        .map(walkdir::DirEntry::into_path)
        .filter(|path| path.extension().is_some_and(|ext| ext == "ray"))
        .collect();
    found.sort();
    found
}

fn format_one(path: &Path, args: &FmtArgs) -> Result<Outcome, String> {
    let from_stdin = path.as_os_str() == "-";
    let located_at = if from_stdin {
        let cwd = std::env::current_dir().map_err(|err| format!("no current folder: {err}"))?;
        cwd.join("<stdin>")
    } else {
        path.to_path_buf()
    };
    let loaded = raykit_settings::Workspace::default().for_scene(&located_at);
    let settings = loaded?;
    let limit = settings.analysis.preprocess.limits.max_file_size;
    let (name, bytes) = if from_stdin {
        ("<stdin>".to_owned(), crate::files::read_stdin(limit)?)
    } else {
        let bytes = crate::files::read_scene(path, limit)?;
        (path.display().to_string(), bytes)
    };
    let source = SourceFile::from_bytes(name.as_str(), Some(located_at.clone()), bytes);
    let formatted = match &args.range {
        None => format_file(
            &source.text,
            Some(&located_at),
            &settings.analysis.preprocess,
            &DiskLoader,
            &settings.format,
        ),
        Some(range) => {
            let errors = raykit_fmt::syntax_error_offsets(
                &source.text,
                Some(&located_at),
                &settings.analysis.preprocess,
                &DiskLoader,
            );
            let range = range.offsets(&source.text);
            let mut text = source.text.to_string();
            if let Some(edit) = raykit_fmt::format_range(&text, &errors, range, &settings.format) {
                text.replace_range(edit.range, &edit.new_text);
            }
            text
        }
    };
    let original = source.original_bytes();
    let formatted_bytes = with_invalid_bytes(&formatted, &source);
    let changed = formatted_bytes != original;
    if args.diff && changed {
        print_diff(&name, &source.text, &formatted);
    }
    if args.check && changed {
        println!("{name}");
    }
    if !args.check && !args.diff {
        if from_stdin {
            std::io::stdout()
                .write_all(&formatted_bytes)
                .map_err(|err| format!("cannot write standard output: {err}"))?;
        } else if changed {
            crate::files::write_atomically(path, &formatted_bytes)
                .map_err(|err| format!("cannot write {}: {err}", path.display()))?;
        }
    }
    Ok(if changed {
        Outcome::Changed
    } else {
        Outcome::Unchanged
    })
}

/// The formatted text with the file's invalid UTF-8 bytes put back. Each
/// was read as one `?`; the formatter moves only whitespace, so the `?`s
/// of the output are those of the input, in the same order.
fn with_invalid_bytes(formatted: &str, source: &SourceFile) -> Vec<u8> {
    let mut bytes = formatted.as_bytes().to_vec();
    if source.invalid_bytes.is_empty() {
        return bytes;
    }
    let mut invalid = source.invalid_bytes.iter().peekable();
    let input_marks = source
        .text
        .bytes()
        .enumerate()
        .filter(|&(_, byte)| byte == b'?')
        .map(|(offset, _)| offset as u32);
    let output_marks = formatted
        .bytes()
        .enumerate()
        .filter(|&(_, byte)| byte == b'?')
        .map(|(offset, _)| offset);
    for (input, output) in input_marks.zip(output_marks) {
        if let Some(bad) = invalid.next_if(|bad| bad.offset == input) {
            bytes[output] = bad.byte;
        }
    }
    bytes
}

fn print_diff(name: &str, before: &str, after: &str) {
    let diff = similar::TextDiff::from_lines(before, after);
    let unified = diff
        .unified_diff()
        .context_radius(3)
        .header(name, name)
        .to_string();
    let stdout = std::io::stdout();
    let _ = stdout.lock().write_all(unified.as_bytes());
}
