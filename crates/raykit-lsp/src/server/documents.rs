//! Open documents: their text as edits arrive.

use super::*;

impl Shared {
    pub(super) async fn did_open(self: &Arc<Self>, params: DidOpenTextDocumentParams) {
        let document = params.text_document;
        {
            let mut state = self.state();
            // Opened twice: the new text replaces the old as an edit would,
            // so that an analysis of the old text cannot publish last.
            match state.documents.get_mut(&document.uri) {
                Some(open) => {
                    open.text = document.text;
                    open.text_changed(document.version);
                }
                None => {
                    let opened = Document::new(document.text, document.version);
                    state.documents.insert(document.uri.clone(), opened);
                }
            }
        }
        self.analyze_in_background(document.uri);
    }

    pub(super) async fn did_change(self: &Arc<Self>, params: DidChangeTextDocumentParams) {
        let uri = params.text_document.uri;
        {
            let mut state = self.state();
            let encoding = state.encoding;
            let Some(document) = state.documents.get_mut(&uri) else {
                return;
            };
            for change in params.content_changes {
                apply_change(&mut document.text, change, encoding);
            }
            document.text_changed(params.text_document.version);
        }
        self.analyze_in_background(uri);
    }

    pub(super) async fn did_close(&self, params: DidCloseTextDocumentParams) {
        let uri = params.text_document.uri;
        {
            let mut state = self.state();
            state.documents.remove(&uri);
            state.sent_tokens.remove(&uri);
        }
        self.client.publish_diagnostics(uri, Vec::new(), None).await;
    }
}

/// Applies one change to `text`: a range replacement, or the whole text.
fn apply_change(text: &mut String, change: TextDocumentContentChangeEvent, encoding: Encoding) {
    let Some(range) = change.range else {
        *text = change.text;
        return;
    };
    let (start, end) = convert::text_range(text, range, encoding);
    text.replace_range(start..end, &change.text);
}
