use std::collections::HashMap;
use std::fmt;

use ariadne::{Cache, Color, Config, IndexType, Label as AriadneLabel, Report, ReportKind, Source};
use raykit_span::{FileId, SourceDb};

use crate::{Diagnostic, Severity};

/// Renders diagnostics for the terminal. Keeps the ariadne view of each file
/// it has shown, so rendering many diagnostics of one large file splits its
/// lines once.
pub struct Renderer<'db> {
    db: &'db SourceDb,
    color: bool,
    sources: HashMap<FileId, Source<String>>,
}

impl<'db> Renderer<'db> {
    pub fn new(db: &'db SourceDb, color: bool) -> Self {
        Renderer {
            db,
            color,
            sources: HashMap::new(),
        }
    }

    pub fn render(&mut self, diagnostic: &Diagnostic) -> String {
        let kind = match diagnostic.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
            Severity::Info | Severity::Hint => ReportKind::Advice,
        };
        let primary = (diagnostic.span.file, diagnostic.span.range());
        let mut report = Report::build(kind, primary.clone())
            .with_config(
                Config::default()
                    .with_index_type(IndexType::Byte)
                    .with_color(self.color),
            )
            .with_code(diagnostic.code)
            .with_message(&diagnostic.message);
        let main_label = if diagnostic.label.is_empty() {
            &diagnostic.message
        } else {
            &diagnostic.label
        };
        let mut label = AriadneLabel::new(primary).with_message(main_label);
        if self.color {
            label = label.with_color(Color::Red);
        }
        report = report.with_label(label);
        for related in &diagnostic.related {
            let mut label = AriadneLabel::new((related.span.file, related.span.range()))
                .with_message(&related.message);
            if self.color {
                label = label.with_color(Color::Blue);
            }
            report = report.with_label(label);
        }
        for note in &diagnostic.notes {
            report = report.with_note(note);
        }
        for fix in &diagnostic.fixes {
            report = report.with_help(&fix.title);
        }
        let mut out = Vec::new();
        // Writing into a Vec cannot fail; a missing source only loses context lines.
        let _ = report.finish().write(&mut *self, &mut out);
        String::from_utf8_lossy(&out).into_owned()
    }
}

impl Cache<FileId> for Renderer<'_> {
    type Storage = String;

    fn fetch(&mut self, id: &FileId) -> Result<&Source<String>, impl fmt::Debug> {
        let db = self.db;
        if (id.0 as usize) >= db.len() {
            return Err(format!("no file {}", id.0));
        }
        Ok(self
            .sources
            .entry(*id)
            .or_insert_with(|| Source::from(db.get(*id).text.to_string())))
    }

    fn display<'a>(&self, id: &'a FileId) -> Option<impl fmt::Display + 'a> {
        Some(self.db.get(*id).name.clone())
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
}
