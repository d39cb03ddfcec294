use std::collections::HashMap;
use std::fmt;
use std::ops::Range;

use ariadne::{Cache, Color, Config, IndexType, Label as AriadneLabel, Report, ReportKind, Source};
use raykit_span::{FileId, SourceDb, SourceFile, Span};

use crate::{Diagnostic, Severity};

/// Source lines longer than this many bytes are shown clipped to windows
/// around the label ends on them: a report must not print a 100 MB line.
pub const MAX_SHOWN_LINE: usize = 400;
/// Bytes shown on each side of a label end on a clipped line.
const CLIP_CONTEXT: usize = 60;
/// Stands for the text left out of a clipped line.
const ELISION: &str = "…";
/// Messages, labels and notes are clipped to this many bytes (one may
/// quote a name that is the whole of a huge file).
const MAX_MESSAGE: usize = 1000;

/// Which text ariadne is shown for a file: the whole of it, or this
/// diagnostic's excerpt with long lines clipped; and in which snippet.
/// ariadne puts all labels of one source under one header, so a label on
/// another line than the finding's gets a snippet (and a header naming
/// its line) of its own by being shown as another source of the same text.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum SourceKey {
    Whole(FileId, Snippet),
    Excerpt(FileId, Snippet),
}

/// 0 is the finding's own snippet; a related label on another line has
/// its index in the labels plus one.
type Snippet = usize;

/// Renders diagnostics for the terminal. Keeps the ariadne view of each file
/// it has shown, so rendering many diagnostics of one large file splits its
/// lines once.
pub struct Renderer<'db> {
    db: &'db SourceDb,
    color: bool,
    sources: HashMap<FileId, Source<String>>,
    /// The excerpts of the diagnostic being rendered.
    excerpts: HashMap<FileId, Source<String>>,
}

impl<'db> Renderer<'db> {
    pub fn new(db: &'db SourceDb, color: bool) -> Self {
        Renderer {
            db,
            color,
            sources: HashMap::new(),
            excerpts: HashMap::new(),
        }
    }

    pub fn render(&mut self, diagnostic: &Diagnostic) -> String {
        let kind = match diagnostic.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
            Severity::Info | Severity::Hint => ReportKind::Advice,
        };
        let spans: Vec<Span> = std::iter::once(diagnostic.span)
            .chain(diagnostic.related.iter().map(|label| label.span))
            .collect();
        let mut places = self.place_spans(&spans);
        self.separate_other_lines(&spans, &mut places);
        let primary = places[0].clone();
        let mut report = Report::build(kind, primary.clone())
            .with_config(
                Config::default()
                    .with_index_type(IndexType::Byte)
                    .with_color(self.color),
            )
            .with_code(diagnostic.code)
            .with_message(clip_message(&diagnostic.message));
        let main_label = if diagnostic.label.is_empty() {
            &diagnostic.message
        } else {
            &diagnostic.label
        };
        let mut label = AriadneLabel::new(primary).with_message(clip_message(main_label));
        if self.color {
            label = label.with_color(Color::Red);
        }
        report = report.with_label(label);
        // ariadne starts a new snippet whenever the source changes from one
        // label to the next: the labels of the finding's own snippet first.
        let mut related: Vec<_> = diagnostic.related.iter().zip(&places[1..]).collect();
        related.sort_by_key(|(_, place)| place.0 != places[0].0);
        for (related, place) in related {
            let mut label =
                AriadneLabel::new(place.clone()).with_message(clip_message(&related.message));
            if self.color {
                label = label.with_color(Color::Blue);
            }
            report = report.with_label(label);
        }
        for note in &diagnostic.notes {
            report = report.with_note(clip_message(note));
        }
        for fix in &diagnostic.fixes {
            report = report.with_help(clip_message(&fix.title));
        }
        let mut out = Vec::new();
        // Writing into a Vec cannot fail; a missing source only loses context lines.
        let _ = report.finish().write(&mut *self, &mut out);
        let mut text = String::from_utf8_lossy(&out).into_owned();
        self.restore_header_columns(&spans, &places, &mut text);
        text
    }

    /// Where ariadne is to find each span: in the whole file, or, when a
    /// line the diagnostic shows is too long, in an excerpt of the file.
    fn place_spans(&mut self, spans: &[Span]) -> Vec<(SourceKey, Range<usize>)> {
        self.excerpts.clear();
        let mut excerpt_maps: HashMap<FileId, Option<Excerpt>> = HashMap::new();
        spans
            .iter()
            .map(|span| {
                let excerpt = excerpt_maps.entry(span.file).or_insert_with(|| {
                    let ends: Vec<usize> = spans
                        .iter()
                        .filter(|other| other.file == span.file)
                        .flat_map(|other| [other.start as usize, other.end as usize])
                        .collect();
                    let db = self.db;
                    ((span.file.0 as usize) < db.len())
                        .then(|| Excerpt::of(db.get(span.file), &ends))
                        .flatten()
                });
                match excerpt {
                    Some(excerpt) => {
                        self.excerpts
                            .entry(span.file)
                            .or_insert_with(|| Source::from(excerpt.text.clone()));
                        let range =
                            excerpt.map(span.start as usize)..excerpt.map(span.end as usize);
                        (SourceKey::Excerpt(span.file, 0), range)
                    }
                    None => (SourceKey::Whole(span.file, 0), span.range()),
                }
            })
            .collect()
    }

    /// Gives each related label on another line of the finding's file a
    /// snippet of its own.
    fn separate_other_lines(&self, spans: &[Span], places: &mut [(SourceKey, Range<usize>)]) {
        let line = |span: &Span| {
            ((span.file.0 as usize) < self.db.len())
                .then(|| self.db.get(span.file).line_col(span.start).line)
        };
        let primary_line = line(&spans[0]);
        for (index, (span, (key, _))) in spans.iter().zip(places.iter_mut()).enumerate().skip(1) {
            if span.file == spans[0].file && line(span) != primary_line {
                *key = match *key {
                    SourceKey::Whole(file, _) => SourceKey::Whole(file, index),
                    SourceKey::Excerpt(file, _) => SourceKey::Excerpt(file, index),
                };
            }
        }
    }

    /// ariadne counts a header's column in the text it is shown, which for
    /// an excerpt lacks the start of a clipped line: put back the column of
    /// the whole file. Lines are the same, as an excerpt keeps every line
    /// break before it.
    fn restore_header_columns(
        &mut self,
        spans: &[Span],
        places: &[(SourceKey, Range<usize>)],
        text: &mut String,
    ) {
        let mut done: Vec<FileId> = Vec::new();
        for (span, (key, range)) in spans.iter().zip(places) {
            if !matches!(key, SourceKey::Excerpt(..)) || done.contains(&span.file) {
                continue;
            }
            done.push(span.file);
            let shown = self
                .excerpts
                .get(&span.file)
                .and_then(|s| header_position(s, range.start));
            let file = self.db.get(span.file);
            let whole = file.text.get(..span.start as usize).map(|before| {
                let line = file.line_col(span.start).line;
                let line_start = file.lines().line_start(line).unwrap_or(0) as usize;
                before
                    .get(line_start..)
                    .map_or(0, |text| text.chars().count())
                    + 1
            });
            let (Some((line, shown_col)), Some(true_col)) = (shown, whole) else {
                continue;
            };
            let name = clip_message(&file.name);
            let written = format!(" {name}:{line}:{shown_col} ");
            // The first line is the message; headers come after it.
            let from = text.find('\n').unwrap_or(0);
            if let Some(at) = text[from..].find(&written) {
                let at = from + at;
                text.replace_range(
                    at..at + written.len(),
                    &format!(" {name}:{line}:{true_col} "),
                );
            }
        }
    }

    /// The whole file as ariadne sees it, built on first use.
    fn whole(&mut self, file: FileId) -> Option<&Source<String>> {
        let db = self.db;
        if (file.0 as usize) >= db.len() {
            return None;
        }
        Some(
            self.sources
                .entry(file)
                .or_insert_with(|| Source::from(ariadne_text(&db.get(file).text))),
        )
    }
}

/// The text as ariadne is to see it, each character replaced keeping its
/// length in bytes and characters, so that offsets, lines and columns stay
/// those of raykit:
/// - vertical tab and form feed, blanks to raykit (and rayshade), where
///   ariadne would end a line;
/// - control characters, which a terminal would obey (a scene's bytes must
///   not move the cursor or retitle the window), and the line separators
///   and bidirectional overrides, which would end lines or reorder them.
fn ariadne_text(text: &str) -> String {
    if !text.as_bytes().iter().any(is_suspect) {
        return text.to_owned();
    }
    text.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => c,
            '\x0B' | '\x0C' => ' ',
            c if c.is_control() && c.len_utf8() == 1 => '?',
            c if c.is_control() => '¿',
            c if is_invisible_layout(c) => '\u{FFFD}',
            other => other,
        })
        .collect()
}

/// Every character that is shown replaced or escaped starts with one of
/// these bytes (tab, line feed and carriage return aside); other characters
/// starting with 0xC2 or 0xE2 only cost the slow path.
fn is_suspect(byte: &u8) -> bool {
    matches!(byte, 0..=0x08 | 0x0B..=0x0C | 0x0E..=0x1F | 0x7F | 0xC2 | 0xE2)
}

/// The line and paragraph separators and the bidirectional embeddings,
/// overrides and isolates: characters that change how the text around
/// them is laid out. Each is three bytes in UTF-8, as U+FFFD is.
fn is_invisible_layout(c: char) -> bool {
    matches!(c, '\u{2028}'..='\u{202E}' | '\u{2066}'..='\u{2069}')
}

/// The 1-based line and column ariadne writes in a header for `offset`.
fn header_position(source: &Source<String>, offset: usize) -> Option<(usize, usize)> {
    let (line, index, byte_col) = source.get_byte_line(offset)?;
    let line_text = source.get_line_text(line)?;
    let prefix = line_text.get(..byte_col.min(line_text.len()))?;
    Some((index + 1, prefix.chars().count() + 1))
}

/// A message, label, note or file name as printed: clipped to
/// [`MAX_MESSAGE`] bytes, with control and layout characters escaped.
fn clip_message(message: &str) -> String {
    // Unlike a file's text, a message keeps no tab nor carriage return: a
    // file name with a tab in it would break the header's layout.
    let escaped = |byte: u8| is_suspect(&byte) || matches!(byte, b'\t' | b'\r');
    if message.len() <= MAX_MESSAGE && !message.bytes().any(escaped) {
        return message.to_owned();
    }
    let mut end = message.len().min(MAX_MESSAGE);
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    let mut shown = String::with_capacity(end + ELISION.len());
    for c in message[..end].chars() {
        if c.is_control() && c != '\n' || is_invisible_layout(c) {
            shown.extend(c.escape_unicode());
        } else {
            shown.push(c);
        }
    }
    if end < message.len() {
        shown.push_str(ELISION);
    }
    shown
}

/// The part of a file that one diagnostic shows, with long lines clipped:
/// an empty line for each line before the first shown (so that ariadne
/// numbers lines as in the file), then the shown lines, each one longer
/// than [`MAX_SHOWN_LINE`] cut down to windows around the label ends on it.
struct Excerpt {
    text: String,
    /// Copied stretches: (offset in the file, offset in `text`, length).
    pieces: Vec<(usize, usize, usize)>,
}

impl Excerpt {
    /// `None` when every line from the first label end to the last is short
    /// enough to be shown whole, or an end lies outside the file. Works
    /// from raykit's line index, so that a file whose lines are all short
    /// is never split twice and a huge one is not handed to ariadne whole.
    fn of(file: &SourceFile, ends: &[usize]) -> Option<Excerpt> {
        let full: &str = &file.text;
        if ends.iter().any(|&end| end > full.len()) {
            return None;
        }
        let index = file.lines();
        let line_of = |offset: usize| file.line_col(offset as u32).line;
        let lines: Vec<u32> = ends.iter().map(|&end| line_of(end)).collect();
        let first = *lines.iter().min()?;
        let last = *lines.iter().max()?;
        let bounds = |line: u32| {
            let start = index.line_start(line).unwrap_or(full.len() as u32) as usize;
            let end = index
                .line_start(line + 1)
                .map_or(full.len(), |next| next as usize);
            (start, end)
        };
        let long = |line: u32| {
            let (start, end) = bounds(line);
            end - start > MAX_SHOWN_LINE
        };
        if !(first..=last).any(long) {
            return None;
        }
        let mut excerpt = Excerpt {
            text: "\n".repeat(first as usize),
            pieces: Vec::new(),
        };
        for line in first..=last {
            let (start, end) = bounds(line);
            if !long(line) {
                excerpt.copy(full, start..end);
                continue;
            }
            let content_end = start + full[start..end].trim_end_matches(['\r', '\n']).len();
            let mut windows: Vec<Range<usize>> = Vec::new();
            for (&at, _) in ends.iter().zip(&lines).filter(|(_, &on)| on == line) {
                let near = at.min(content_end);
                let from = floor_boundary(full, near.saturating_sub(CLIP_CONTEXT).max(start));
                let to = if at > content_end {
                    // An end inside the line break: the break is kept whole.
                    end
                } else {
                    ceil_boundary(full, (near + CLIP_CONTEXT).min(content_end))
                };
                windows.push(from..to);
            }
            if windows.is_empty() {
                // A line inside a label spanning several lines.
                windows.push(start..ceil_boundary(full, (start + CLIP_CONTEXT).min(content_end)));
            }
            windows.sort_by_key(|window| window.start);
            let mut cursor = start;
            for window in merge(windows) {
                if window.start > cursor {
                    excerpt.text.push_str(ELISION);
                }
                excerpt.copy(full, window.clone());
                cursor = window.end;
            }
            if cursor < content_end {
                excerpt.text.push_str(ELISION);
            }
            if cursor < end && end > content_end {
                excerpt.text.push('\n');
            }
        }
        excerpt.text = ariadne_text(&excerpt.text);
        Some(excerpt)
    }

    fn copy(&mut self, full: &str, range: Range<usize>) {
        self.pieces
            .push((range.start, self.text.len(), range.len()));
        self.text.push_str(&full[range]);
    }

    /// Where a label end of the file lies in the excerpt.
    fn map(&self, offset: usize) -> usize {
        let at = self
            .pieces
            .partition_point(|&(from, _, len)| from + len < offset);
        match self.pieces.get(at) {
            Some(&(from, to, len)) if from <= offset => to + (offset - from).min(len),
            _ => self.text.len(),
        }
    }
}

/// Overlapping or touching windows, sorted by start, joined.
fn merge(windows: Vec<Range<usize>>) -> Vec<Range<usize>> {
    let mut merged: Vec<Range<usize>> = Vec::new();
    for window in windows {
        match merged.last_mut() {
            Some(last) if window.start <= last.end => last.end = last.end.max(window.end),
            _ => merged.push(window),
        }
    }
    merged
}

fn floor_boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn ceil_boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at += 1;
    }
    at
}

impl Cache<SourceKey> for Renderer<'_> {
    type Storage = String;

    fn fetch(&mut self, key: &SourceKey) -> Result<&Source<String>, impl fmt::Debug> {
        match *key {
            SourceKey::Whole(file, _) => self.whole(file).ok_or(file),
            SourceKey::Excerpt(file, _) => self.excerpts.get(&file).ok_or(file),
        }
    }

    fn display<'a>(&self, key: &'a SourceKey) -> Option<impl fmt::Display + 'a> {
        let (SourceKey::Whole(file, _) | SourceKey::Excerpt(file, _)) = *key;
        ((file.0 as usize) < self.db.len()).then(|| clip_message(&self.db.get(file).name))
    }
}

/// Renders one diagnostic; see [`Renderer`] for many.
pub fn render(db: &SourceDb, diagnostic: &Diagnostic, color: bool) -> String {
    Renderer::new(db, color).render(diagnostic)
}

#[cfg(test)]
mod tests {
    use super::*;
    use raykit_span::{SourceFile, Span};

    #[test]
    fn shows_file_line_and_column() {
        let mut db = SourceDb::new();
        let file = db.add(SourceFile::from_text(
            "scene.ray",
            None,
            "eyep 0 0 0\nsphere 1 2 3\n",
        ));
        let diagnostic = Diagnostic::error(
            "syntax",
            Span::new(file, 11, 17),
            "`sphere` takes 4 numbers, found 3",
        )
        .with_note("a sphere is `sphere [surface] radius x y z`");
        let text = render(&db, &diagnostic, false);
        assert!(text.contains("scene.ray:2:1"), "{text}");
        assert!(text.contains("`sphere` takes 4 numbers, found 3"), "{text}");
        assert!(text.contains("a sphere is"), "{text}");
    }

    #[test]
    fn a_related_label_on_another_line_gets_its_own_header() {
        let mut db = SourceDb::new();
        let text = "eyep 0 0 0\nlookp 0 0 0\nsphere 1 0 0 0\n";
        let file = db.add(SourceFile::from_text("scene.ray", None, text));
        let diagnostic = Diagnostic::error("coincident", Span::new(file, 11, 22), "both (0 0 0)")
            .with_related(Span::new(file, 0, 10), "the eye is here")
            .with_related(Span::new(file, 11, 16), "on the same line");
        let shown = render(&db, &diagnostic, false);
        // The finding's header, then one naming line 1 for the eye; the
        // label on the finding's own line stays in its snippet.
        let headers: Vec<&str> = shown.lines().filter(|l| l.contains("─[ ")).collect();
        assert_eq!(headers.len(), 2, "{shown}");
        assert!(headers[0].contains("scene.ray:2:1"), "{shown}");
        assert!(headers[1].contains("scene.ray:1:1"), "{shown}");
        let eye = shown.find("the eye is here").unwrap();
        assert!(shown.find("scene.ray:1:1").unwrap() < eye, "{shown}");
    }

    /// A scene with one long line: `head`, `filler` bytes of spaces, then
    /// `tail`, and a second short line.
    fn long_line_db(head: &str, filler: usize, tail: &str) -> (SourceDb, FileId) {
        let mut db = SourceDb::new();
        let text = format!("{head}{}{tail}\nsphere 1 0 0 0\n", " ".repeat(filler));
        let file = db.add(SourceFile::from_text("long.ray", None, text));
        (db, file)
    }

    #[test]
    fn a_long_line_is_clipped_around_the_span_with_the_true_column() {
        let (db, file) = long_line_db("eyep 0 0 0", 200_000, "bogus");
        let at = 10 + 200_000;
        let diagnostic = Diagnostic::error(
            "syntax",
            Span::new(file, at, at + 5),
            "`bogus` starts no item",
        );
        let text = render(&db, &diagnostic, false);
        assert!(text.len() < 2_000, "{} bytes: {text}", text.len());
        assert!(text.contains(&format!("long.ray:1:{}", at + 1)), "{text}");
        assert!(text.contains("…"), "{text}");
        assert!(text.contains("bogus"), "{text}");
        assert!(
            !text.contains("eyep"),
            "the far start of the line is left out: {text}"
        );
    }

    #[test]
    fn a_span_at_the_start_of_a_long_line_keeps_its_start() {
        let (db, file) = long_line_db("eyep 0 0 0", 100_000, "x");
        let diagnostic = Diagnostic::error("syntax", Span::new(file, 0, 4), "eyep here");
        let text = render(&db, &diagnostic, false);
        assert!(text.len() < 2_000, "{} bytes", text.len());
        assert!(text.contains("long.ray:1:1"), "{text}");
        assert!(text.contains("eyep 0 0 0"), "{text}");
    }

    #[test]
    fn a_span_covering_a_long_line_shows_both_ends() {
        let (db, file) = long_line_db("start", 50_000, "stop");
        let end = 5 + 50_000 + 4;
        let diagnostic = Diagnostic::error("syntax", Span::new(file, 0, end), "all of it")
            .with_related(Span::new(file, end + 1, end + 7), "and the sphere");
        let text = render(&db, &diagnostic, false);
        assert!(text.len() < 3_000, "{} bytes", text.len());
        assert!(text.contains("start") && text.contains("stop"), "{text}");
        assert!(
            text.contains(" 2 │ sphere 1 0 0 0"),
            "the next line is line 2: {text}"
        );
    }

    #[test]
    fn a_long_line_below_others_keeps_its_line_number() {
        let mut db = SourceDb::new();
        let text = format!("a\nb\nc\n{}oops\n", "1 ".repeat(10_000));
        let file = db.add(SourceFile::from_text("deep.ray", None, text));
        let at = 6 + 20_000;
        let diagnostic = Diagnostic::error("syntax", Span::new(file, at, at + 4), "oops");
        let text = render(&db, &diagnostic, false);
        assert!(text.contains(&format!("deep.ray:4:{}", 20_001)), "{text}");
        assert!(text.contains(" 4 │ …"), "{text}");
        assert!(text.len() < 2_000, "{} bytes", text.len());
    }

    #[test]
    fn form_feeds_do_not_end_lines() {
        let mut db = SourceDb::new();
        let file = db.add(SourceFile::from_text(
            "ff.ray",
            None,
            "eyep 0 0 0 \x0c lookp 0 0 0\nbogus\n",
        ));
        let at = 25;
        let diagnostic = Diagnostic::error("syntax", Span::new(file, at, at + 5), "bogus");
        assert_eq!(db.get(file).line_col(at).line, 1);
        let text = render(&db, &diagnostic, false);
        assert!(text.contains("ff.ray:2:1"), "{text}");
    }

    #[test]
    fn a_huge_message_is_clipped() {
        let mut db = SourceDb::new();
        let file = db.add(SourceFile::from_text("m.ray", None, "x\n"));
        let name = "n".repeat(1_000_000);
        let diagnostic = Diagnostic::error(
            "undefined-name",
            Span::new(file, 0, 1),
            format!("`{name}` is not defined"),
        );
        let text = render(&db, &diagnostic, false);
        assert!(text.len() < 5_000, "{} bytes", text.len());
        assert!(text.contains("m.ray:1:1"), "{text}");
    }

    #[test]
    fn control_characters_reach_the_terminal_escaped() {
        let mut db = SourceDb::new();
        let file = db.add(SourceFile::from_text(
            "esc\x1b[2J.ray",
            None,
            "eyep 0 0 0 /* \x1b]0;owned\x07 \u{9b}2J \u{202e}txt */ bogus\n",
        ));
        let at = db.get(file).text.find("bogus").unwrap() as u32;
        let diagnostic = Diagnostic::error("syntax", Span::new(file, at, at + 5), "bogus \x1b[31m")
            .with_note("a note \u{202e} reversed");
        let text = render(&db, &diagnostic, false);
        for forbidden in ['\x1b', '\x07', '\u{9b}', '\u{202e}'] {
            assert!(!text.contains(forbidden), "{forbidden:?} printed: {text}");
        }
        let column = db.get(file).text[..at as usize].chars().count() + 1;
        assert!(text.contains(&format!(":1:{column} ]")), "{text}");
        assert!(text.contains("bogus \\u{1b}[31m"), "{text}");
    }

    #[test]
    fn a_tab_in_a_file_name_or_a_message_is_escaped() {
        let mut db = SourceDb::new();
        let file = db.add(SourceFile::from_text("a\tb.ray", None, "bogus\n"));
        let diagnostic = Diagnostic::error("syntax", Span::new(file, 0, 5), "tab\there");
        let text = render(&db, &diagnostic, false);
        assert!(!text.contains('\t'), "a tab printed: {text}");
        assert!(text.contains("a\\u{9}b.ray"), "{text}");
        assert!(text.contains("tab\\u{9}here"), "{text}");
    }
}
