//! What an editor asks about a scene, answered from an [`Analysis`] in
//! byte spans, free of any protocol: the language server only converts
//! positions and shapes. Each module answers one kind of question.

mod actions;
mod arguments;
mod colors;
mod completion;
mod hover;
mod keywords;
mod navigation;
mod rename;
mod semantic;
mod signature;
mod structure;
mod symbols;

pub use actions::{fix_all, quick_fixes, Action, ActionKind};
pub use colors::{color_text, document_colors, Swatch};
pub use completion::{completions, Completion, CompletionKind};
pub use hover::{hover, Hover};
pub use keywords::{keyword_doc, KeywordDoc, Param, Role};
pub use navigation::{definition, references};
pub use rename::{invalid_new_name, prepare_rename, rename};
pub use semantic::{semantic_tokens, SemanticKind, SemanticToken};
pub use signature::{
    inlay_hints, signature_help, signature_of_keyword, InlayHint, InlayKind, Signature,
};
pub use structure::{document_links, folding_ranges, selection_ranges, Fold, FoldKind, Link};
pub use symbols::{document_symbols, Symbol, SymbolKind};

pub use raykit_analysis::Analysis;

#[cfg(test)]
mod tests {
    use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};

    pub fn analyse(text: &str) -> super::Analysis {
        analyze(
            "test.ray",
            None,
            text.as_bytes().to_vec(),
            &AnalysisOptions::default(),
            &DiskLoader,
        )
    }
}
