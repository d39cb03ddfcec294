//! Semantic tokens, full and as edits to the last ones sent.

use super::*;

impl Shared {
    fn remember_tokens(&self, uri: &Uri, tokens: &[SemanticToken]) -> String {
        let mut state = self.state();
        state.next_result_id += 1;
        let id = state.next_result_id.to_string();
        state
            .sent_tokens
            .insert(uri.clone(), (id.clone(), tokens.to_vec()));
        id
    }

    pub(super) async fn semantic_tokens_full(
        &self,
        params: SemanticTokensParams,
    ) -> Result<Option<SemanticTokensResult>> {
        let uri = params.text_document.uri;
        self.caught_up(&uri).await;
        guarded("semantic_tokens_full", || {
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let data = encode_semantic_tokens(&snapshot);
            let result_id = self.remember_tokens(&uri, &data);
            Ok(Some(SemanticTokensResult::Tokens(SemanticTokens {
                result_id: Some(result_id),
                data,
            })))
        })
    }

    pub(super) async fn semantic_tokens_full_delta(
        &self,
        params: SemanticTokensDeltaParams,
    ) -> Result<Option<SemanticTokensFullDeltaResult>> {
        let uri = params.text_document.uri;
        self.caught_up(&uri).await;
        guarded("semantic_tokens_full_delta", || {
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let data = encode_semantic_tokens(&snapshot);
            let previous = self
                .state()
                .sent_tokens
                .get(&uri)
                .filter(|(id, _)| *id == params.previous_result_id)
                .map(|(_, tokens)| tokens.clone());
            let result_id = self.remember_tokens(&uri, &data);
            Ok(Some(match previous {
                Some(previous) => SemanticTokensFullDeltaResult::TokensDelta(SemanticTokensDelta {
                    result_id: Some(result_id),
                    edits: token_edits(&previous, &data),
                }),
                None => SemanticTokensFullDeltaResult::Tokens(SemanticTokens {
                    result_id: Some(result_id),
                    data,
                }),
            }))
        })
    }
}

/// One edit turning `old` into `new`: the tokens between their common
/// beginning and end. Offsets count integers, five to a token.
fn token_edits(old: &[SemanticToken], new: &[SemanticToken]) -> Vec<SemanticTokensEdit> {
    let prefix = old.iter().zip(new).take_while(|(a, b)| a == b).count();
    let suffix = old[prefix..]
        .iter()
        .rev()
        .zip(new[prefix..].iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    if prefix == old.len() && prefix == new.len() {
        return Vec::new();
    }
    vec![SemanticTokensEdit {
        start: (prefix * 5) as u32,
        delete_count: ((old.len() - prefix - suffix) * 5) as u32,
        data: Some(new[prefix..new.len() - suffix].to_vec()),
    }]
}

/// Delta-encodes tokens, splitting any that spans lines (a long comment).
fn encode_semantic_tokens(snapshot: &Snapshot) -> Vec<SemanticToken> {
    let analysis = &snapshot.analysis;
    let file = analysis.db.get(analysis.root);
    let mut encoded = Vec::new();
    let (mut previous_line, mut previous_start) = (0, 0);
    for token in raykit_ide::semantic_tokens(analysis) {
        let mut start = token.span.start;
        for piece in file.slice(token.span).split_inclusive('\n') {
            let content = piece.trim_end_matches(['\n', '\r']);
            let end = start + content.len() as u32;
            if end > start {
                let from = convert::position(file, start, snapshot.encoding);
                let to = convert::position(file, end, snapshot.encoding);
                let delta_line = from.line - previous_line;
                let delta_start = if delta_line == 0 {
                    from.character - previous_start
                } else {
                    from.character
                };
                encoded.push(SemanticToken {
                    delta_line,
                    delta_start,
                    length: to.character - from.character,
                    token_type: semantic_type(token.kind),
                    token_modifiers_bitset: 0,
                });
                (previous_line, previous_start) = (from.line, from.character);
            }
            start += piece.len() as u32;
        }
    }
    encoded
}

fn semantic_type(kind: SemanticKind) -> u32 {
    SemanticKind::ALL
        .iter()
        .position(|k| *k == kind)
        .unwrap_or(0) as u32
}
