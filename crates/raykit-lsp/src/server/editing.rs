//! Writing a scene: completion, signature help, inlay hints, rename,
//! code actions and formatting.

use super::*;

impl Shared {
    fn format_document(
        &self,
        uri: &Uri,
        range: Option<Range>,
        editor: &FormattingOptions,
    ) -> Result<Option<Vec<TextEdit>>> {
        let path = uri.to_file_path().map(|p| p.into_owned());
        let (text, encoding, policy) = {
            let state = self.state();
            let Some(document) = state.documents.get(uri) else {
                return Ok(None);
            };
            let policy = state
                .preprocess
                .read_policy(&state.workspace, path.as_deref());
            (document.text.clone(), state.encoding, policy)
        };
        let loaded = self.settings_for(path.as_deref());
        guarded("formatting", || {
            let settings = &loaded;
            let indent = match (editor.insert_spaces, u8::try_from(editor.tab_size)) {
                (true, Ok(width)) => raykit_fmt::Indent::Spaces(width),
                (true, Err(_)) => raykit_fmt::Indent::Spaces(u8::MAX),
                (false, _) => raykit_fmt::Indent::Tab,
            };
            let options = settings.format_with(Some(raykit_fmt::FormatOptions { indent }));
            let errors = raykit_fmt::syntax_error_offsets(
                &text,
                path.as_deref(),
                &settings.analysis.preprocess,
                &ConfinedLoader(&policy),
            );
            let file = raykit_span::SourceFile::from_text("formatted", None, text.as_str());
            let edit = match range {
                None => {
                    let formatted = raykit_fmt::format_source(&text, &errors, &options);
                    (formatted != text).then_some(raykit_fmt::TextEdit {
                        range: 0..text.len(),
                        new_text: formatted,
                    })
                }
                Some(range) => {
                    let start = convert::offset(&file, range.start, encoding) as usize;
                    let end = convert::offset(&file, range.end, encoding) as usize;
                    let (start, end) = (start.min(end), start.max(end));
                    raykit_fmt::format_range(&text, &errors, start..end, &options)
                }
            };
            Ok(Some(
                edit.map(|edit| {
                    let range = convert::offsets_range(
                        &file,
                        edit.range.start as u32,
                        edit.range.end as u32,
                        encoding,
                    );
                    TextEdit::new(range, edit.new_text)
                })
                .into_iter()
                .collect(),
            ))
        })
    }

    pub(super) async fn completion(
        &self,
        params: CompletionParams,
    ) -> Result<Option<CompletionResponse>> {
        self.caught_up(&params.text_document_position.text_document.uri)
            .await;
        guarded("completion", || {
            let position = params.text_document_position;
            let Some(snapshot) = self.snapshot(&position.text_document.uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            let items = raykit_ide::completions(&snapshot.analysis, snapshot.analysis.root, offset);
            Ok(Some(CompletionResponse::Array(
                items.into_iter().map(completion_item).collect(),
            )))
        })
    }

    pub(super) async fn signature_help(
        &self,
        params: SignatureHelpParams,
    ) -> Result<Option<SignatureHelp>> {
        self.caught_up(&params.text_document_position_params.text_document.uri)
            .await;
        guarded("signature_help", || {
            let position = params.text_document_position_params;
            let Some(snapshot) = self.snapshot(&position.text_document.uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            let Some(signature) =
                raykit_ide::signature_help(&snapshot.analysis, snapshot.analysis.root, offset)
            else {
                return Ok(None);
            };
            let parameters = signature
                .params()
                .into_iter()
                .map(|param| ParameterInformation {
                    label: ParameterLabel::Simple(param.name.to_owned()),
                    documentation: None,
                })
                .collect();
            Ok(Some(SignatureHelp {
                signatures: vec![SignatureInformation {
                    label: signature.keyword.synopsis.to_owned(),
                    documentation: Some(Documentation::String(
                        signature.keyword.summary.to_owned(),
                    )),
                    parameters: Some(parameters),
                    active_parameter: signature.active.map(|i| i as u32),
                }],
                active_signature: Some(0),
                active_parameter: signature.active.map(|i| i as u32),
            }))
        })
    }

    pub(super) async fn inlay_hint(
        &self,
        params: InlayHintParams,
    ) -> Result<Option<Vec<InlayHint>>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("inlay_hint", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let root = snapshot.analysis.root;
            let span = snapshot.root_span(params.range);
            let file = snapshot.analysis.db.get(root);
            let choice = self.state().inlay;
            let hints = raykit_ide::inlay_hints(&snapshot.analysis, root, span)
                .into_iter()
                .filter(|hint| choice.wants(hint.kind))
                .map(|hint| InlayHint {
                    position: convert::position(file, hint.offset, snapshot.encoding),
                    label: InlayHintLabel::String(hint.label),
                    kind: Some(match hint.kind {
                        InlayKind::Parameter => InlayHintKind::PARAMETER,
                        InlayKind::Value => InlayHintKind::TYPE,
                    }),
                    text_edits: None,
                    tooltip: None,
                    padding_left: None,
                    padding_right: Some(hint.kind == InlayKind::Parameter),
                    data: None,
                })
                .collect();
            Ok(Some(hints))
        })
    }

    pub(super) async fn prepare_rename(
        &self,
        params: TextDocumentPositionParams,
    ) -> Result<Option<PrepareRenameResponse>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("prepare_rename", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(params.position);
            match raykit_ide::prepare_rename(&snapshot.analysis, snapshot.analysis.root, offset) {
                Ok(span) => Ok(Some(PrepareRenameResponse::Range(snapshot.range(span)))),
                Err(reason) => Err(jsonrpc::Error::invalid_params(reason)),
            }
        })
    }

    pub(super) async fn rename(&self, params: RenameParams) -> Result<Option<WorkspaceEdit>> {
        self.caught_up(&params.text_document_position.text_document.uri)
            .await;
        guarded("rename", || {
            if let Some(reason) = raykit_ide::invalid_new_name(&params.new_name) {
                return Err(jsonrpc::Error::invalid_params(reason));
            }
            let position = params.text_document_position;
            let uri = position.text_document.uri;
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            let spans = raykit_ide::rename(&snapshot.analysis, snapshot.analysis.root, offset)
                .map_err(jsonrpc::Error::invalid_params)?;
            let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
            for span in spans {
                if let Some(location) = snapshot.location(span, &uri) {
                    changes
                        .entry(location.uri)
                        .or_default()
                        .push(TextEdit::new(location.range, params.new_name.clone()));
                }
            }
            Ok(Some(WorkspaceEdit::new(changes)))
        })
    }

    pub(super) async fn code_action(
        &self,
        params: CodeActionParams,
    ) -> Result<Option<CodeActionResponse>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("code_action", || {
            let uri = params.text_document.uri;
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let range = snapshot.root_span(params.range);
            let findings = &snapshot.analysis.findings;
            let wants = |kind: &CodeActionKind| {
                params.context.only.as_ref().is_none_or(|only| {
                    only.iter()
                        .any(|wanted| kind.as_str().starts_with(wanted.as_str()))
                })
            };
            let mut actions = Vec::new();
            if wants(&CodeActionKind::QUICKFIX) {
                actions.extend(raykit_ide::quick_fixes(&snapshot.analysis, findings, range));
            }
            if wants(&CodeActionKind::SOURCE_FIX_ALL) {
                actions.extend(raykit_ide::fix_all(findings));
            }
            Ok(Some(
                actions
                    .into_iter()
                    .map(|action| {
                        CodeActionOrCommand::CodeAction(code_action(&snapshot, &uri, action))
                    })
                    .collect(),
            ))
        })
    }

    pub(super) async fn formatting(
        &self,
        params: DocumentFormattingParams,
    ) -> Result<Option<Vec<TextEdit>>> {
        self.format_document(&params.text_document.uri, None, &params.options)
    }

    pub(super) async fn range_formatting(
        &self,
        params: DocumentRangeFormattingParams,
    ) -> Result<Option<Vec<TextEdit>>> {
        self.format_document(
            &params.text_document.uri,
            Some(params.range),
            &params.options,
        )
    }
}

fn completion_item(completion: raykit_ide::Completion) -> CompletionItem {
    let kind = match completion.kind {
        IdeCompletionKind::Keyword => CompletionItemKind::KEYWORD,
        IdeCompletionKind::Snippet => CompletionItemKind::SNIPPET,
        IdeCompletionKind::Surface => CompletionItemKind::STRUCT,
        IdeCompletionKind::Object => CompletionItemKind::CLASS,
        IdeCompletionKind::Variable => CompletionItemKind::VARIABLE,
        IdeCompletionKind::Builtin => CompletionItemKind::FUNCTION,
    };
    let is_snippet = completion.snippet.is_some();
    CompletionItem {
        label: completion.label,
        kind: Some(kind),
        detail: completion.detail,
        insert_text: completion.snippet,
        insert_text_format: is_snippet.then_some(InsertTextFormat::SNIPPET),
        ..CompletionItem::default()
    }
}

fn code_action(snapshot: &Snapshot, uri: &Uri, action: raykit_ide::Action<'_>) -> CodeAction {
    let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
    for edit in &action.edits {
        if let Some(location) = snapshot.location(edit.span, uri) {
            changes
                .entry(location.uri)
                .or_default()
                .push(TextEdit::new(location.range, edit.replacement.clone()));
        }
    }
    CodeAction {
        title: action.title,
        kind: Some(match action.kind {
            raykit_ide::ActionKind::QuickFix => CodeActionKind::QUICKFIX,
            raykit_ide::ActionKind::FixAll => CodeActionKind::SOURCE_FIX_ALL,
        }),
        diagnostics: action.resolves.map(|finding| {
            vec![convert::diagnostic(
                &snapshot.analysis,
                finding,
                uri,
                snapshot.encoding,
            )]
        }),
        edit: Some(WorkspaceEdit::new(changes)),
        is_preferred: Some(action.preferred),
        ..CodeAction::default()
    }
}
