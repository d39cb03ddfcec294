//! Completion: what may be written at the cursor, judged from the tokens
//! before it (which works while the line is still unfinished).

use raykit_analysis::Analysis;
use raykit_lexer::{tokenize, TokenKind};
use raykit_scene::names::NameKind;
use raykit_span::FileId;

use crate::keywords::{keyword_doc, Role, KEYWORDS};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum CompletionKind {
    Keyword,
    Snippet,
    Surface,
    Object,
    Variable,
    Builtin,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Completion {
    pub label: String,
    pub kind: CompletionKind,
    pub detail: Option<String>,
    /// Text with `${n:name}` tab stops, for snippets.
    pub snippet: Option<String>,
}

const LIGHT_TYPES: &[&str] = &[
    "ambient",
    "point",
    "directional",
    "extended",
    "spot",
    "area",
];
const TEXTURES: &[&str] = &[
    "checker", "blotch", "bump", "marble", "fbm", "fbmbump", "wood", "gloss", "cloud", "sky",
    "stripe", "windy", "mount", "image",
];
const MAPPINGS: &[&str] = &["uv", "spherical", "cylindrical", "planar"];
const COMPONENTS: &[&str] = &[
    "ambient", "diffuse", "body", "specular", "reflect", "transp", "specpow", "bump", "index",
];
const BUILTINS: &[&str] = &[
    "pi", "dtor", "rtod", "time", "frame", "sin", "cos", "tan", "asin", "acos", "atan", "sqrt",
    "hypot", "linear",
];

/// Where the cursor stands, as far as completion cares.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Context {
    Expression,
    LightType,
    TextureType,
    Mapping,
    ImageComponent,
    Filter,
    Jitter,
    ObjectName,
    /// Where a surface may stand (a primitive's first argument, ...).
    Surface,
    /// After a surface component, inside a surface.
    SurfaceComponents,
    Item,
}

fn context(text: &str, offset: u32) -> Context {
    let tokens: Vec<_> = tokenize(&text[..offset as usize])
        .into_iter()
        .filter(|t| !t.kind.is_trivia() && t.end() <= offset)
        .collect();
    let depth: i32 = tokens
        .iter()
        .rev()
        .take_while(|t| !t.kind.is_keyword())
        .map(|t| match t.kind {
            TokenKind::LParen => 1,
            TokenKind::RParen => -1,
            _ => 0,
        })
        .sum();
    if depth > 0 {
        return Context::Expression;
    }
    let word = |i: usize| tokens.get(i).map(|t| &text[t.range()]);
    let Some(last) = tokens.len().checked_sub(1) else {
        return Context::Item;
    };
    // The keyword the cursor follows, past its numbers.
    let keyword_at = tokens.iter().rposition(|t| t.kind.is_keyword());
    let numbers_since = keyword_at.map_or(0, |k| last - k);
    match keyword_at.and_then(word) {
        Some("light") => Context::LightType,
        Some("texture") if numbers_since == 0 => Context::TextureType,
        Some("map") if numbers_since == 0 => Context::Mapping,
        Some("component") if numbers_since == 0 => Context::ImageComponent,
        Some("filter") if numbers_since == 0 => Context::Filter,
        Some("sample") if numbers_since == 1 => Context::Jitter,
        Some("object") if numbers_since == 0 => Context::ObjectName,
        Some("checker" | "textsurf" | "applysurf") if numbers_since == 0 => Context::Surface,
        Some(keyword) => match keyword_doc(keyword).map(|doc| doc.role) {
            Some(Role::Primitive) if numbers_since == 0 => Context::Surface,
            Some(Role::SurfaceComponent) => Context::SurfaceComponents,
            Some(Role::Surface) if keyword == "surface" && numbers_since >= 1 => {
                Context::SurfaceComponents
            }
            _ => Context::Item,
        },
        None => Context::Item,
    }
}

fn keywords(words: &[&str], kind: CompletionKind) -> Vec<Completion> {
    words
        .iter()
        .map(|word| Completion {
            label: (*word).to_owned(),
            kind,
            detail: keyword_doc(word).map(|doc| doc.summary.to_owned()),
            snippet: None,
        })
        .collect()
}

fn names(analysis: &Analysis, kind: NameKind, as_completion: CompletionKind) -> Vec<Completion> {
    let mut found: Vec<Completion> = analysis
        .scene
        .names
        .definitions
        .iter()
        .filter(|d| d.target.kind() == kind)
        .map(|d| Completion {
            label: d.name.to_string(),
            kind: as_completion,
            detail: Some(kind.noun().to_owned()),
            snippet: None,
        })
        .collect();
    found.dedup_by(|a, b| a.label == b.label);
    found
}

/// `sphere ${1:radius} ${2:centre_x} ...` for every primitive and light.
fn snippets() -> Vec<Completion> {
    KEYWORDS
        .iter()
        .filter(|doc| {
            matches!(doc.role, Role::Primitive)
                || (doc.role == Role::Light && doc.keyword != "light")
        })
        .filter(|doc| !doc.params.is_empty() || !doc.repeated.is_empty())
        .map(|doc| {
            let mut stop = 0;
            let mut body = String::new();
            for param in doc.params.iter().chain(doc.repeated) {
                for axis in 0..param.numbers {
                    stop += 1;
                    let name = param.name.replace(' ', "_");
                    let placeholder = match param.numbers {
                        1 => name,
                        3 => format!("{name}_{}", ["x", "y", "z"][axis as usize]),
                        _ => format!("{name}_{}", axis + 1),
                    };
                    body.push_str(&format!(" ${{{stop}:{placeholder}}}"));
                }
            }
            let snippet = if doc.role == Role::Light {
                format!("light ${{{}:intensity}} {}{body}", stop + 1, doc.keyword)
            } else {
                format!("{}{body}", doc.keyword)
            };
            Completion {
                label: if doc.role == Role::Light {
                    format!("light {}", doc.keyword)
                } else {
                    doc.keyword.to_owned()
                },
                kind: CompletionKind::Snippet,
                detail: Some(doc.synopsis.to_owned()),
                snippet: Some(snippet),
            }
        })
        .collect()
}

/// What may be written at `offset` in `file`.
pub fn completions(analysis: &Analysis, file: FileId, offset: u32) -> Vec<Completion> {
    let text = &analysis.db.get(file).text;
    let offset = offset.min(text.len() as u32);
    let components: Vec<&str> = KEYWORDS
        .iter()
        .filter(|doc| doc.role == Role::SurfaceComponent)
        .map(|doc| doc.keyword)
        .collect();
    let mut items: Vec<&str> = KEYWORDS
        .iter()
        .filter(|doc| {
            !matches!(doc.role, Role::SurfaceComponent | Role::Texture)
                && !LIGHT_TYPES[1..].contains(&doc.keyword)
        })
        .map(|doc| doc.keyword)
        .collect();
    // Words that follow an object, offered once however the table files
    // them.
    for word in [
        "end",
        "texture",
        "translate",
        "scale",
        "rotate",
        "transform",
    ] {
        if !items.contains(&word) {
            items.push(word);
        }
    }
    match context(text, offset) {
        Context::Expression => {
            let mut found = names(analysis, NameKind::Variable, CompletionKind::Variable);
            found.extend(keywords(BUILTINS, CompletionKind::Builtin));
            found
        }
        Context::LightType => keywords(LIGHT_TYPES, CompletionKind::Keyword),
        Context::TextureType => keywords(TEXTURES, CompletionKind::Keyword),
        Context::Mapping => keywords(MAPPINGS, CompletionKind::Keyword),
        Context::ImageComponent => keywords(COMPONENTS, CompletionKind::Keyword),
        Context::Filter => keywords(&["box", "gauss"], CompletionKind::Keyword),
        Context::Jitter => keywords(&["jitter", "nojitter"], CompletionKind::Keyword),
        Context::ObjectName => {
            let mut found = names(analysis, NameKind::Object, CompletionKind::Object);
            found.extend(names(analysis, NameKind::Surface, CompletionKind::Surface));
            found
        }
        Context::Surface => {
            let mut found = names(analysis, NameKind::Surface, CompletionKind::Surface);
            found.extend(keywords(&components, CompletionKind::Keyword));
            found.extend(keywords(&["cursurf"], CompletionKind::Keyword));
            found
        }
        Context::SurfaceComponents => {
            let mut found = keywords(&components, CompletionKind::Keyword);
            found.extend(keywords(&items, CompletionKind::Keyword));
            found
        }
        Context::Item => {
            // A keyword with a snippet is offered as the snippet alone.
            let snippets = snippets();
            let plain: Vec<&str> = items
                .iter()
                .copied()
                .filter(|word| !snippets.iter().any(|s| s.label == *word))
                .collect();
            let mut found = keywords(&plain, CompletionKind::Keyword);
            found.extend(snippets);
            found
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::analyse;

    #[test]
    fn every_item_is_offered_once() {
        for text in ["", "sphere 1 0 0 0\n", "surface s diffuse 1 1 1 "] {
            let labels = labels_at_end(text);
            let mut seen = std::collections::HashSet::new();
            let twice: Vec<&String> = labels.iter().filter(|l| !seen.insert(*l)).collect();
            assert!(twice.is_empty(), "{text:?}: {twice:?}");
        }
    }

    fn labels_at_end(text: &str) -> Vec<String> {
        let analysis = analyse(text);
        completions(&analysis, analysis.root, text.len() as u32)
            .into_iter()
            .map(|c| c.label)
            .collect()
    }

    #[test]
    fn after_a_light_only_light_types() {
        assert_eq!(
            labels_at_end("light 1 "),
            LIGHT_TYPES
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
        );
        assert_eq!(labels_at_end("light 1 1 1 ").len(), 6);
    }

    #[test]
    fn surfaces_objects_and_variables_where_they_may_stand() {
        let scene = "surface red diffuse 1 0 0\nname thing sphere 1 0 0 0\ndefine k 2\n";
        let at_sphere = labels_at_end(&format!("{scene}sphere "));
        assert!(
            at_sphere.contains(&"red".to_owned()) && at_sphere.contains(&"ambient".to_owned()),
            "{at_sphere:?}"
        );
        let at_object = labels_at_end(&format!("{scene}object "));
        assert!(at_object.contains(&"thing".to_owned()), "{at_object:?}");
        let in_expression = labels_at_end(&format!("{scene}sphere 1 (k + "));
        assert!(
            in_expression.contains(&"k".to_owned()) && in_expression.contains(&"linear".to_owned())
        );
        let in_surface = labels_at_end("surface s diffuse 1 1 1 ");
        assert!(in_surface.contains(&"specpow".to_owned()), "{in_surface:?}");
    }

    #[test]
    fn items_and_snippets_at_the_start() {
        let analysis = analyse("");
        let found = completions(&analysis, analysis.root, 0);
        let sphere = found
            .iter()
            .find(|c| c.kind == CompletionKind::Snippet && c.label == "sphere")
            .unwrap();
        assert_eq!(
            sphere.snippet.as_deref(),
            Some("sphere ${1:radius} ${2:centre_x} ${3:centre_y} ${4:centre_z}")
        );
        let spot = found.iter().find(|c| c.label == "light spot").unwrap();
        assert!(
            spot.snippet
                .as_deref()
                .unwrap()
                .starts_with("light ${10:intensity} spot ${1:position_x}"),
            "{spot:?}"
        );
        assert!(found.iter().any(|c| c.label == "eyep"));
        assert!(
            found.iter().all(|c| c.label != "diffuse"),
            "components only inside surfaces"
        );
    }
}
