//! `/* raykit: allow(rule-name, other-rule) */` on the line before a
//! finding silences it. Rules may be named by name or code.

use raykit_diagnostics::Diagnostic;
use raykit_lexer::TokenKind;
use raykit_span::{FileId, SourceDb};
use rustc_hash::FxHashMap;

use crate::rules;

/// The allow comments of each file, read when a finding first needs them.
#[derive(Default)]
pub(crate) struct AllowComments {
    /// By file: the line each comment ends on, and the rules it names.
    files: FxHashMap<FileId, Vec<(u32, Vec<&'static str>)>>,
}

impl AllowComments {
    pub fn allows(&mut self, db: &SourceDb, diagnostic: &Diagnostic) -> bool {
        let file = diagnostic.span.file;
        if (file.0 as usize) >= db.len() {
            return false;
        }
        let comments = self.files.entry(file).or_insert_with(|| read(db, file));
        if comments.is_empty() {
            return false;
        }
        let line = db.get(file).line_col(diagnostic.span.start).line;
        comments.iter().any(|(comment_line, names)| {
            *comment_line + 1 == line && names.contains(&diagnostic.code)
        })
    }
}

const MARKER: &str = "raykit:";

fn read(db: &SourceDb, file: FileId) -> Vec<(u32, Vec<&'static str>)> {
    let source = db.get(file);
    // Lexing the file again costs about as much as lexing it did; most
    // files have no allow comment at all.
    if !source.text.contains(MARKER) {
        return Vec::new();
    }
    raykit_lexer::tokenize(&source.text)
        .into_iter()
        .filter(|token| token.kind == TokenKind::Comment)
        .filter_map(|token| {
            let end = token.start + token.len;
            let names = allowed_rules(&source.text[token.start as usize..end as usize])?;
            Some((source.line_col(end).line, names))
        })
        .collect()
}

/// The rules a comment's text allows; `None` when it is no allow comment.
/// Unknown names are left out (they silence nothing).
fn allowed_rules(comment: &str) -> Option<Vec<&'static str>> {
    let body = comment
        .trim_start_matches("/*")
        .trim_start_matches("//")
        .trim_end_matches("*/")
        .trim();
    let rest = body.strip_prefix(MARKER)?.trim_start();
    let list = rest.strip_prefix("allow(")?;
    let list = &list[..list.find(')')?];
    Some(
        list.split(',')
            .filter_map(|name| rules::find(name.trim()))
            .map(|rule| rule.name)
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::allowed_rules;

    #[test]
    fn names_and_codes() {
        assert_eq!(
            allowed_rules("/* raykit: allow(unused-surface, RK205) */"),
            Some(vec!["unused-surface", "unused-object"])
        );
        assert_eq!(allowed_rules("/* raykit: allow(nonsense) */"), Some(vec![]));
        assert_eq!(allowed_rules("/* just a comment */"), None);
    }
}
