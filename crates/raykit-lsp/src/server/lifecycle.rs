//! Starting, stopping and the workspace: capabilities, settings, folders
//! and watched files.

use super::*;

impl Shared {
    pub(super) async fn initialize(&self, params: InitializeParams) -> Result<InitializeResult> {
        let encoding = negotiate_encoding(&params);
        {
            let mut state = self.state();
            state.encoding = encoding;
            state.workspace = workspace_folders(&params);
            if let Some(options) = &params.initialization_options {
                state.inlay.update(options);
                state.preprocess.update(options);
            }
            self.settings.set_overrides(state.preprocess.overrides());
            state.can_watch_files = params
                .capabilities
                .workspace
                .as_ref()
                .and_then(|workspace| workspace.did_change_watched_files.as_ref())
                .and_then(|watched| watched.dynamic_registration)
                .unwrap_or(false);
        }
        let position_encoding = match encoding {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        };
        Ok(InitializeResult {
            server_info: Some(ServerInfo {
                name: "raykit".to_owned(),
                version: Some(env!("CARGO_PKG_VERSION").to_owned()),
            }),
            capabilities: ServerCapabilities {
                position_encoding: Some(position_encoding),
                text_document_sync: Some(TextDocumentSyncCapability::Kind(
                    TextDocumentSyncKind::INCREMENTAL,
                )),
                hover_provider: Some(HoverProviderCapability::Simple(true)),
                definition_provider: Some(OneOf::Left(true)),
                references_provider: Some(OneOf::Left(true)),
                document_highlight_provider: Some(OneOf::Left(true)),
                document_symbol_provider: Some(OneOf::Left(true)),
                completion_provider: Some(CompletionOptions {
                    trigger_characters: Some(vec![" ".to_owned(), "(".to_owned()]),
                    ..CompletionOptions::default()
                }),
                signature_help_provider: Some(SignatureHelpOptions {
                    trigger_characters: Some(vec![" ".to_owned()]),
                    ..SignatureHelpOptions::default()
                }),
                inlay_hint_provider: Some(OneOf::Left(true)),
                rename_provider: Some(OneOf::Right(RenameOptions {
                    prepare_provider: Some(true),
                    work_done_progress_options: WorkDoneProgressOptions::default(),
                })),
                folding_range_provider: Some(FoldingRangeProviderCapability::Simple(true)),
                selection_range_provider: Some(SelectionRangeProviderCapability::Simple(true)),
                document_link_provider: Some(DocumentLinkOptions {
                    resolve_provider: Some(false),
                    work_done_progress_options: WorkDoneProgressOptions::default(),
                }),
                color_provider: Some(ColorProviderCapability::Simple(true)),
                code_action_provider: Some(CodeActionProviderCapability::Options(
                    CodeActionOptions {
                        code_action_kinds: Some(vec![
                            CodeActionKind::QUICKFIX,
                            CodeActionKind::SOURCE_FIX_ALL,
                        ]),
                        ..CodeActionOptions::default()
                    },
                )),
                workspace_symbol_provider: Some(OneOf::Left(true)),
                workspace: Some(WorkspaceServerCapabilities {
                    workspace_folders: Some(WorkspaceFoldersServerCapabilities {
                        supported: Some(true),
                        change_notifications: Some(OneOf::Left(true)),
                    }),
                    file_operations: None,
                }),
                document_formatting_provider: Some(OneOf::Left(true)),
                document_range_formatting_provider: Some(OneOf::Left(true)),
                execute_command_provider: Some(ExecuteCommandOptions {
                    commands: vec![PREVIEW_COMMAND.to_owned()],
                    ..ExecuteCommandOptions::default()
                }),
                semantic_tokens_provider: Some(
                    SemanticTokensServerCapabilities::SemanticTokensOptions(
                        SemanticTokensOptions {
                            legend: SemanticTokensLegend {
                                token_types: SEMANTIC_TYPES.to_vec(),
                                token_modifiers: Vec::new(),
                            },
                            full: Some(SemanticTokensFullOptions::Delta { delta: Some(true) }),
                            ..SemanticTokensOptions::default()
                        },
                    ),
                ),
                ..ServerCapabilities::default()
            },
            ..InitializeResult::default()
        })
    }

    /// After initialization: ask to hear of changes to any `raykit.toml`,
    /// where the client lets the server ask.
    pub(super) async fn initialized(&self, _params: InitializedParams) {
        if !self.state().can_watch_files {
            return;
        }
        let watchers = DidChangeWatchedFilesRegistrationOptions {
            watchers: vec![FileSystemWatcher {
                glob_pattern: GlobPattern::String(format!("**/{}", raykit_config::FILE_NAME)),
                kind: None,
            }],
        };
        let registration = Registration {
            id: "raykit-config-watcher".to_owned(),
            method: "workspace/didChangeWatchedFiles".to_owned(),
            register_options: serde_json::to_value(watchers).ok(),
        };
        if let Err(error) = self.client.register_capability(vec![registration]).await {
            let message = format!("cannot watch raykit.toml files: {error}");
            self.client.log_message(MessageType::WARNING, message).await;
        }
    }

    pub(super) async fn shutdown(&self) -> Result<()> {
        self.shut_down.store(true, Ordering::Relaxed);
        Ok(())
    }

    pub(super) async fn did_change_configuration(
        self: &Arc<Self>,
        params: DidChangeConfigurationParams,
    ) {
        {
            let mut state = self.state();
            state.inlay.update(&params.settings["raykit"]);
            state.preprocess.update(&params.settings["raykit"]);
            self.settings.set_overrides(state.preprocess.overrides());
        }
        self.reanalyze_all();
    }

    pub(super) async fn did_change_workspace_folders(
        self: &Arc<Self>,
        params: DidChangeWorkspaceFoldersParams,
    ) {
        {
            let mut state = self.state();
            let removed: Vec<PathBuf> = folder_paths(&params.event.removed).collect();
            state.workspace.retain(|folder| !removed.contains(folder));
            state.workspace.extend(folder_paths(&params.event.added));
        }
        self.reanalyze_all();
    }

    /// A `raykit.toml` (or an included file) changed on disk: its settings
    /// are read again, and every open document analysed again.
    pub(super) async fn did_change_watched_files(
        self: &Arc<Self>,
        params: DidChangeWatchedFilesParams,
    ) {
        for change in &params.changes {
            if let Some(path) = change.uri.to_file_path() {
                self.settings.forget(&path);
            }
        }
        self.reanalyze_all();
    }
}

fn folder_paths(folders: &[WorkspaceFolder]) -> impl Iterator<Item = PathBuf> + '_ {
    folders
        .iter()
        .filter_map(|folder| Some(folder.uri.to_file_path()?.into_owned()))
}

/// The workspace folders, else the root URI (or path) of older clients.
fn workspace_folders(params: &InitializeParams) -> Vec<PathBuf> {
    if let Some(folders) = &params.workspace_folders {
        return folder_paths(folders).collect();
    }
    #[allow(deprecated, reason = "older clients send only the root")]
    let root = params
        .root_uri
        .as_ref()
        .and_then(|uri| Some(uri.to_file_path()?.into_owned()))
        .or_else(|| params.root_path.as_ref().map(PathBuf::from));
    root.into_iter().collect()
}

fn negotiate_encoding(params: &InitializeParams) -> Encoding {
    let offered = params
        .capabilities
        .general
        .as_ref()
        .and_then(|general| general.position_encodings.as_ref());
    match offered {
        Some(kinds) if kinds.contains(&PositionEncodingKind::UTF8) => Encoding::Utf8,
        _ => Encoding::Utf16,
    }
}
