//! Byte spans to protocol positions and back, in the negotiated encoding,
//! and raykit's values to their protocol shapes.

use raykit_analysis::Analysis;
use raykit_diagnostics::{Diagnostic, Severity};
use raykit_span::{Encoding, FileId, LineCol, LineIndex, SourceFile, Span};
use tower_lsp_server::ls_types as lsp;

/// The URI scheme of links to a rule's explanation: `raykit-rule:no-light`.
pub const RULE_SCHEME: &str = "raykit-rule";

pub fn position(file: &SourceFile, offset: u32, encoding: Encoding) -> lsp::Position {
    let at = file.lines().line_col(&file.text, offset, encoding);
    lsp::Position::new(at.line, at.col)
}

pub fn offset(file: &SourceFile, position: lsp::Position, encoding: Encoding) -> u32 {
    let at = LineCol {
        line: position.line,
        col: position.character,
    };
    file.lines().offset(&file.text, at, encoding)
}

/// The byte offsets of `range` in `text`, in order even when the client
/// sent its ends the wrong way round.
pub fn text_range(text: &str, range: lsp::Range, encoding: Encoding) -> (usize, usize) {
    let lines = LineIndex::new(text);
    let offset = |position: lsp::Position| {
        let at = LineCol {
            line: position.line,
            col: position.character,
        };
        lines.offset(text, at, encoding) as usize
    };
    let (start, end) = (offset(range.start), offset(range.end));
    (start.min(end), start.max(end))
}

pub fn range(file: &SourceFile, span: Span, encoding: Encoding) -> lsp::Range {
    offsets_range(file, span.start, span.end, encoding)
}

pub fn offsets_range(file: &SourceFile, start: u32, end: u32, encoding: Encoding) -> lsp::Range {
    lsp::Range::new(
        position(file, start, encoding),
        position(file, end, encoding),
    )
}

/// The URI of a file of the analysis: its path, or the document's own URI
/// for the root (an unsaved buffer has no path of its own).
pub fn uri_of(analysis: &Analysis, file: FileId, root_uri: &lsp::Uri) -> Option<lsp::Uri> {
    if file == analysis.root {
        return Some(root_uri.clone());
    }
    analysis
        .db
        .get(file)
        .path
        .as_ref()
        .and_then(lsp::Uri::from_file_path)
}

pub fn diagnostic(
    analysis: &Analysis,
    diagnostic: &Diagnostic,
    root_uri: &lsp::Uri,
    encoding: Encoding,
) -> lsp::Diagnostic {
    let file = analysis.db.get(diagnostic.span.file);
    let severity = match diagnostic.severity {
        Severity::Error => lsp::DiagnosticSeverity::ERROR,
        Severity::Warning => lsp::DiagnosticSeverity::WARNING,
        Severity::Info => lsp::DiagnosticSeverity::INFORMATION,
        Severity::Hint => lsp::DiagnosticSeverity::HINT,
    };
    let related: Vec<lsp::DiagnosticRelatedInformation> = diagnostic
        .related
        .iter()
        .filter_map(|label| {
            let uri = uri_of(analysis, label.span.file, root_uri)?;
            let file = analysis.db.get(label.span.file);
            Some(lsp::DiagnosticRelatedInformation {
                location: lsp::Location::new(uri, range(file, label.span, encoding)),
                message: label.message.clone(),
            })
        })
        .collect();
    let mut message = diagnostic.message.clone();
    for note in &diagnostic.notes {
        message.push_str("\n\nnote: ");
        message.push_str(note);
    }
    // A lint rule's explanation, served by the `raykit/ruleExplanation`
    // request (the VS Code extension opens these links).
    let code_description = raykit_lint::rules::by_name(diagnostic.code)
        .and_then(|rule| format!("{RULE_SCHEME}:{}", rule.name).parse().ok())
        .map(|href| lsp::CodeDescription { href });
    lsp::Diagnostic {
        range: range(file, diagnostic.span, encoding),
        code_description,
        severity: Some(severity),
        code: Some(lsp::NumberOrString::String(diagnostic.code.to_owned())),
        source: Some("raykit".to_owned()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..lsp::Diagnostic::default()
    }
}
