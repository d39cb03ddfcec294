//! Findings for machines: `--format json`, `sarif` and `github`.
//!
//! Each checked file's diagnostics become owned [`Finding`]s (positions
//! resolved while the file's sources are at hand), which the formats then
//! serialise. The JSON shape is documented in the README and versioned by
//! [`JSON_VERSION`]; fields are only ever added.

use raykit_diagnostics::{Diagnostic, Severity};
use raykit_lint::RULES;
use raykit_span::{Encoding, SourceDb, Span};
use serde::Serialize;
use serde_json::{json, Value};

/// Bumped only when a field changes meaning or goes away.
pub const JSON_VERSION: u32 = 1;

/// A position: line and column from 1, the column in UTF-16 code units
/// (as LSP and SARIF count), and the byte offset from 0.
#[derive(Clone, Copy, Serialize)]
pub struct Position {
    pub line: u32,
    pub column: u32,
    pub offset: u32,
}

#[derive(Clone, Serialize)]
pub struct Location {
    pub file: String,
    pub start: Position,
    pub end: Position,
}

#[derive(Clone, Serialize)]
pub struct Related {
    #[serde(flatten)]
    pub location: Location,
    pub message: String,
}

#[derive(Clone, Serialize)]
pub struct FixEdit {
    #[serde(flatten)]
    pub location: Location,
    pub replacement: String,
}

#[derive(Clone, Serialize)]
pub struct FixOut {
    pub title: String,
    pub safe: bool,
    pub edits: Vec<FixEdit>,
}

#[derive(Clone, Serialize)]
pub struct Finding {
    pub severity: &'static str,
    /// The rule name (`unused-surface`) or, for findings that are no
    /// rule, the diagnostic's code (`syntax`).
    pub code: &'static str,
    /// The rule's stable code (`RK204`); `null` for findings that are no rule.
    pub rule: Option<&'static str>,
    pub message: String,
    #[serde(flatten)]
    pub location: Location,
    pub label: String,
    pub related: Vec<Related>,
    pub notes: Vec<String>,
    pub fixes: Vec<FixOut>,
    #[serde(skip)]
    level: Severity,
}

impl Finding {
    pub fn new(db: &SourceDb, diagnostic: &Diagnostic) -> Self {
        Finding {
            severity: diagnostic.severity.as_str(),
            code: diagnostic.code,
            rule: raykit_lint::rules::by_name(diagnostic.code).map(|rule| rule.code),
            message: diagnostic.message.clone(),
            location: location(db, diagnostic.span),
            label: diagnostic.label.clone(),
            related: diagnostic
                .related
                .iter()
                .map(|label| Related {
                    location: location(db, label.span),
                    message: label.message.clone(),
                })
                .collect(),
            notes: diagnostic.notes.clone(),
            fixes: diagnostic
                .fixes
                .iter()
                .map(|fix| FixOut {
                    title: fix.title.clone(),
                    safe: fix.safe,
                    edits: fix
                        .edits
                        .iter()
                        .map(|edit| FixEdit {
                            location: location(db, edit.span),
                            replacement: edit.replacement.clone(),
                        })
                        .collect(),
                })
                .collect(),
            level: diagnostic.severity,
        }
    }
}

fn location(db: &SourceDb, span: Span) -> Location {
    if span.file.0 as usize >= db.len() {
        let zero = Position {
            line: 1,
            column: 1,
            offset: 0,
        };
        return Location {
            file: String::new(),
            start: zero,
            end: zero,
        };
    }
    let source = db.get(span.file);
    let position = |offset: u32| {
        let at = source
            .lines()
            .line_col(&source.text, offset, Encoding::Utf16);
        Position {
            line: at.line + 1,
            column: at.col + 1,
            offset,
        }
    };
    Location {
        file: source.name.clone(),
        start: position(span.start),
        end: position(span.end),
    }
}

/// The findings of one checked file, or why it could not be read.
pub struct FileFindings {
    pub path: String,
    pub findings: Vec<Finding>,
    /// Why the file could not be checked; `None` when it was.
    pub error: Option<String>,
}

#[derive(Default, Clone, Copy, Serialize)]
pub struct Summary {
    pub files: usize,
    pub errors: usize,
    pub warnings: usize,
    pub infos: usize,
    pub hints: usize,
}

pub fn json(files: &[FileFindings], summary: &Summary) -> String {
    let value = json!({
        "version": JSON_VERSION,
        "tool": { "name": "raykit", "version": env!("CARGO_PKG_VERSION") },
        "files": files.iter().map(|file| match &file.error {
            None => json!({ "path": file.path, "findings": file.findings }),
            Some(error) => json!({ "path": file.path, "findings": file.findings, "error": error }),
        }).collect::<Vec<_>>(),
        "summary": summary,
    });
    serde_json::to_string_pretty(&value).expect("findings serialise") + "\n"
}

fn sarif_level(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Info | Severity::Hint => "note",
    }
}

/// A relative path or an absolute one as a URI reference: `/` separated,
/// everything but unreserved characters percent-encoded.
fn uri(path: &str) -> String {
    let path = path.replace('\\', "/");
    let mut out = String::with_capacity(path.len());
    if path.starts_with('/') {
        out.push_str("file://");
    }
    for byte in path.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                out.push(byte as char)
            }
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    out
}

fn sarif_region(location: &Location) -> Value {
    json!({
        "startLine": location.start.line,
        "startColumn": location.start.column,
        "endLine": location.end.line,
        "endColumn": location.end.column,
        "charOffset": location.start.offset,
        "charLength": location.end.offset.saturating_sub(location.start.offset),
    })
}

fn sarif_location(location: &Location) -> Value {
    json!({
        "physicalLocation": {
            "artifactLocation": { "uri": uri(&location.file) },
            "region": sarif_region(location),
        }
    })
}

/// SARIF 2.1.0: one run, every rule in the driver, one result a finding.
pub fn sarif(files: &[FileFindings]) -> String {
    let rules: Vec<Value> = RULES
        .iter()
        .map(|rule| {
            json!({
                "id": rule.code,
                "name": rule.name,
                "shortDescription": { "text": rule.summary },
                "fullDescription": { "text": rule.explanation },
                "help": { "text": format!("{}\n\nBad:\n{}\n\nGood:\n{}", rule.explanation, rule.bad, rule.good) },
                "defaultConfiguration": { "level": sarif_level(rule.severity) },
                "properties": { "category": rule.category.as_str() },
            })
        })
        .collect();
    let results: Vec<Value> = files
        .iter()
        .flat_map(|file| &file.findings)
        .map(|finding| {
            let mut result = json!({
                "ruleId": finding.rule.unwrap_or(finding.code),
                "level": sarif_level(finding.level),
                "message": { "text": finding.message },
                "locations": [sarif_location(&finding.location)],
                "properties": { "code": finding.code, "severity": finding.severity },
            });
            if let Some(index) = RULES
                .iter()
                .position(|rule| Some(rule.code) == finding.rule)
            {
                result["ruleIndex"] = json!(index);
            }
            if !finding.related.is_empty() {
                result["relatedLocations"] = finding
                    .related
                    .iter()
                    .enumerate()
                    .map(|(id, related)| {
                        let mut location = sarif_location(&related.location);
                        location["id"] = json!(id);
                        location["message"] = json!({ "text": related.message });
                        location
                    })
                    .collect();
            }
            if !finding.fixes.is_empty() {
                result["fixes"] = finding
                    .fixes
                    .iter()
                    .map(|fix| {
                        json!({
                            "description": { "text": fix.title },
                            "artifactChanges": fix.edits.iter().map(|edit| json!({
                                "artifactLocation": { "uri": uri(&edit.location.file) },
                                "replacements": [{
                                    "deletedRegion": sarif_region(&edit.location),
                                    "insertedContent": { "text": edit.replacement },
                                }],
                            })).collect::<Vec<_>>(),
                        })
                    })
                    .collect();
            }
            result
        })
        .collect();
    let log = json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": { "driver": {
                "name": "raykit",
                "version": env!("CARGO_PKG_VERSION"),
                "rules": rules,
            }},
            "columnKind": "utf16CodeUnits",
            "results": results,
        }],
    });
    serde_json::to_string_pretty(&log).expect("findings serialise") + "\n"
}

/// GitHub Actions workflow commands: one annotation a finding.
pub fn github(files: &[FileFindings]) -> String {
    let mut out = String::new();
    for finding in files.iter().flat_map(|file| &file.findings) {
        let command = match finding.level {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Info | Severity::Hint => "notice",
        };
        let location = &finding.location;
        out.push_str(&format!(
            "::{command} file={},line={},col={},endLine={},endColumn={},title={}::{}\n",
            escape_property(&location.file),
            location.start.line,
            location.start.column,
            location.end.line,
            location.end.column,
            escape_property(&match finding.rule {
                Some(code) => format!("{code} {}", finding.code),
                None => finding.code.to_owned(),
            }),
            escape_data(&finding.message),
        ));
    }
    out
}

fn escape_data(text: &str) -> String {
    text.replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A")
}

fn escape_property(text: &str) -> String {
    escape_data(text).replace(':', "%3A").replace(',', "%2C")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_and_escapes() {
        assert_eq!(uri("a b/c.ray"), "a%20b/c.ray");
        assert_eq!(uri("/x/y.ray"), "file:///x/y.ray");
        assert_eq!(escape_property("a,b:c%"), "a%2Cb%3Ac%25");
        assert_eq!(escape_data("one\ntwo"), "one%0Atwo");
    }
}
