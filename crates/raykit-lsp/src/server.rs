use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use raykit_analysis::{analyze_unless, Analysis};
use raykit_ide::{
    CompletionKind as IdeCompletionKind, InlayKind, SemanticKind, Symbol,
    SymbolKind as IdeSymbolKind,
};
use raykit_span::{Encoding, FileId, Span};
use tower_lsp_server::jsonrpc::{self, Result};
use tower_lsp_server::ls_types::*;
use tower_lsp_server::{Client, LanguageServer};

use crate::confine::{self, ConfinedLoader, ReadPolicy};
use crate::convert;
use editor_settings::{EditorPreprocess, InlayChoice};

// One module per group of features; each adds its handlers to `Shared`,
// and `Backend`'s `LanguageServer` impl below hands every message to them.
mod colors;
mod documents;
mod editing;
mod editor_settings;
mod lifecycle;
mod navigation;
mod preview;
mod semantic;

/// An analysis and the findings of every stage and of the linter, as
/// `raykit check` reports them.
struct Analysed {
    analysis: Analysis,
    findings: Vec<raykit_diagnostics::Diagnostic>,
    /// Where the analysis was allowed to read; the preview keeps to it.
    policy: ReadPolicy,
    /// Where the scene's data files are, as `raykit check` and `raykit
    /// render` find them.
    data: raykit_scene::DataSearch,
}

impl std::ops::Deref for Analysed {
    type Target = Analysis;

    fn deref(&self) -> &Analysis {
        &self.analysis
    }
}

struct Document {
    text: String,
    /// The client's version of `text`, sent back with its diagnostics.
    version: i32,
    /// Whether the text or the settings changed since an analysis last
    /// took them. The client's version cannot tell: a client may repeat or
    /// lower it.
    analysis_wanted: bool,
    /// The newest finished analysis; requests are answered from it while
    /// a newer one runs.
    analysis: Option<Arc<Analysed>>,
    analysing: bool,
    /// Set when an edit makes the running analysis stale, which then stops
    /// at its next stage.
    running: Option<Arc<AtomicBool>>,
    /// Counts every change of the text or the settings: the client's
    /// version cannot tell them apart.
    revision: u64,
    /// The revision of the newest finished analysis, for requests that
    /// wait for the changes sent before them to be analysed.
    analysed: tokio::sync::watch::Sender<u64>,
    /// The preview render running for this document, if any: a newer edit
    /// or preview request cancels it.
    preview: Option<raykit_render::CancelToken>,
}

/// One analysis of a document: the client's version and the revision of
/// the text taken.
struct Round {
    version: i32,
    revision: u64,
    text: String,
}

impl Document {
    fn new(text: String, version: i32) -> Document {
        Document {
            text,
            version,
            analysis_wanted: true,
            analysis: None,
            analysing: false,
            running: None,
            revision: 1,
            analysed: tokio::sync::watch::Sender::new(0),
            preview: None,
        }
    }

    /// After the text changed: the running analysis and preview are stale.
    fn text_changed(&mut self, version: i32) {
        self.version = version;
        if let Some(render) = self.preview.take() {
            render.cancel();
        }
        self.want_analysis();
    }

    /// What an analysis about to start takes.
    fn take_for_analysis(&mut self) -> Round {
        self.analysis_wanted = false;
        Round {
            version: self.version,
            revision: self.revision,
            text: self.text.clone(),
        }
    }

    /// The running analysis, if any, is stale; the next takes the newest
    /// text and settings.
    fn want_analysis(&mut self) {
        self.revision += 1;
        self.analysis_wanted = true;
        if let Some(stale) = &self.running {
            stale.store(true, Ordering::Relaxed);
        }
    }
}

struct State {
    encoding: Encoding,
    inlay: InlayChoice,
    preprocess: EditorPreprocess,
    /// The workspace folders the client named (its root URI when it names
    /// none), where reads are confined to.
    workspace: Vec<PathBuf>,
    documents: HashMap<Uri, Document>,
    /// Whether the client lets the server register for changes to
    /// `raykit.toml` files.
    can_watch_files: bool,
    /// The semantic tokens last sent for each document, by result id, so
    /// that a delta can be computed against them.
    sent_tokens: HashMap<Uri, (String, Vec<SemanticToken>)>,
    next_result_id: u64,
}

pub struct Backend {
    shared: Arc<Shared>,
}

/// What the handlers and the analyses they start in the background share.
pub struct Shared {
    client: Client,
    state: Mutex<State>,
    /// Set by `shutdown`: the process's exit status depends on it.
    shut_down: Arc<AtomicBool>,
    /// Held while a preview renders. Renders share rayon's pool, where a
    /// thread waiting on work stolen from it runs other work meanwhile: a
    /// cancelled render could then end only after a newer one, so renders
    /// take turns instead.
    rendering: Mutex<()>,
    /// Each `raykit.toml`'s settings with the editor's over them, read
    /// once and forgotten when the client says the file changed.
    settings: raykit_settings::Workspace,
}

impl std::ops::Deref for Backend {
    type Target = Shared;

    fn deref(&self) -> &Shared {
        &self.shared
    }
}

/// An analysis and how positions are counted, for answering one request.
struct Snapshot {
    analysis: Arc<Analysed>,
    encoding: Encoding,
}

impl Snapshot {
    fn root_offset(&self, position: Position) -> u32 {
        convert::offset(
            self.analysis.db.get(self.analysis.root),
            position,
            self.encoding,
        )
    }

    /// The span of `range` in the root file, in order even when the
    /// client sent its ends the wrong way round.
    fn root_span(&self, range: Range) -> Span {
        let (start, end) = (self.root_offset(range.start), self.root_offset(range.end));
        Span::new(self.analysis.root, start.min(end), start.max(end))
    }

    fn range(&self, span: Span) -> Range {
        convert::range(self.analysis.db.get(span.file), span, self.encoding)
    }

    fn location(&self, span: Span, root_uri: &Uri) -> Option<Location> {
        let uri = convert::uri_of(&self.analysis, span.file, root_uri)?;
        Some(Location::new(uri, self.range(span)))
    }
}

/// `workspace/executeCommand` with `[uri, {width, height}]` (the size is
/// optional; a width alone keeps the scene's aspect): renders the
/// document's text, with every edit sent before the command, as a preview and answers
/// `{png: base64, width, height, warnings}`, or `{png: null, errors}` when
/// the scene cannot be drawn. A newer edit or preview cancels a running one.
pub const PREVIEW_COMMAND: &str = "raykit.renderPreview";

const SEMANTIC_TYPES: [SemanticTokenType; 9] = [
    SemanticTokenType::KEYWORD,
    SemanticTokenType::NUMBER,
    SemanticTokenType::COMMENT,
    SemanticTokenType::MACRO,
    SemanticTokenType::TYPE,
    SemanticTokenType::CLASS,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::STRING,
];

impl Backend {
    pub fn new(client: Client, shut_down: Arc<AtomicBool>) -> Self {
        let shared = Arc::new(Shared {
            client,
            shut_down,
            rendering: Mutex::new(()),
            settings: raykit_settings::Workspace::default(),
            state: Mutex::new(State {
                encoding: Encoding::Utf16,
                inlay: InlayChoice {
                    parameters: true,
                    values: true,
                },
                preprocess: EditorPreprocess::default(),
                workspace: Vec::new(),
                documents: HashMap::new(),
                can_watch_files: false,
                sent_tokens: HashMap::new(),
                next_result_id: 0,
            }),
        });
        Backend { shared }
    }

    /// `raykit/ruleExplanation` with `{name}` (a rule's name or code): the
    /// text `raykit rule NAME` prints, for the links in diagnostics.
    pub async fn rule_explanation(&self, params: serde_json::Value) -> Result<String> {
        let name = params["name"].as_str().unwrap_or_default();
        raykit_lint::rules::find(name)
            .map(raykit_lint::Rule::explain)
            .ok_or_else(|| jsonrpc::Error::invalid_params(format!("no rule named `{name}`")))
    }

    /// Answers a message the transport guard could not pass on.
    pub async fn invalid_message(&self, params: serde_json::Value) -> Result<serde_json::Value> {
        let (mut error, what) = match params["kind"].as_str() {
            Some(crate::transport::INVALID_REQUEST) => {
                (jsonrpc::Error::invalid_request(), "invalid request")
            }
            Some(crate::transport::METHOD_NOT_FOUND) => {
                (jsonrpc::Error::method_not_found(), "method not found")
            }
            _ => (jsonrpc::Error::parse_error(), "parse error"),
        };
        if let Some(problem) = params["problem"].as_str() {
            error.message = format!("{what}: {problem}").into();
        }
        Err(error)
    }

    pub async fn panic_for_testing(&self, _params: serde_json::Value) -> Result<serde_json::Value> {
        guarded("raykit/panicForTesting", || {
            panic!("a fault injected by a test")
        })
    }
}

impl Shared {
    /// Analyses the document in a task of its own. A notification's
    /// handler must not wait for that: the protocol library runs only a
    /// few handlers at once, and requests would queue behind analyses.
    fn analyze_in_background(self: &Arc<Self>, uri: Uri) {
        let shared = self.clone();
        tokio::spawn(async move { shared.analyze_and_publish(uri).await });
    }

    /// Analyses every open document again, for a change outside them.
    fn reanalyze_all(self: &Arc<Self>) {
        let open: Vec<Uri> = {
            let mut state = self.state();
            state
                .documents
                .iter_mut()
                .map(|(uri, document)| {
                    document.want_analysis();
                    uri.clone()
                })
                .collect()
        };
        for uri in open {
            self.analyze_in_background(uri);
        }
    }

    /// A poisoned lock means a handler panicked mid-update; the documents
    /// are still whole strings, so go on with them.
    fn state(&self) -> MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The edits that format a document (or the items in `range`), from its
    /// current text: formatting must never apply to text the user has
    /// changed since the last analysis.
    /// The settings for the document at `path`: its `raykit.toml`'s with
    /// the editor's over them; the defaults for an unsaved buffer or a
    /// broken file (the CLI reports that; the editor keeps working).
    fn settings_for(&self, path: Option<&Path>) -> Arc<raykit_settings::Settings> {
        path.and_then(|path| self.settings.for_scene(path).ok())
            .unwrap_or_else(|| self.settings.defaults())
    }

    fn snapshot(&self, uri: &Uri) -> Option<Snapshot> {
        let state = self.state();
        let analysis = state.documents.get(uri)?.analysis.clone()?;
        Some(Snapshot {
            analysis,
            encoding: state.encoding,
        })
    }

    /// Analyses the document until its newest text is analysed. One
    /// analysis runs per document at a time: edits that arrive meanwhile
    /// only mark it stale, and the next round takes the newest text, so a
    /// burst of typing on a large scene costs one analysis, not one per key.
    async fn analyze_and_publish(&self, uri: Uri) {
        let Some(mut round) = self.start_analysis(&uri) else {
            return;
        };
        loop {
            let Round {
                version,
                revision,
                text,
            } = round;
            let path = uri.to_file_path().map(|path| path.into_owned());
            let name = path
                .as_ref()
                .map(|path| path.display().to_string())
                .unwrap_or_else(|| uri.as_str().to_owned());
            let (policy, stale) = {
                let mut state = self.state();
                let stale = Arc::new(AtomicBool::new(false));
                if let Some(document) = state.documents.get_mut(&uri) {
                    document.running = Some(stale.clone());
                }
                let policy = state
                    .preprocess
                    .read_policy(&state.workspace, path.as_deref());
                (policy, stale)
            };
            let loaded = self.settings_for(path.as_deref());
            let finished = tokio::task::spawn_blocking(move || {
                let settings = &loaded;
                let data = settings.data_search(path.as_deref());
                let cancelled = || stale.load(Ordering::Relaxed);
                let analysis = analyze_unless(
                    &name,
                    path,
                    text.into_bytes(),
                    &settings.analysis,
                    &ConfinedLoader(&policy),
                    &cancelled,
                )?;
                // A broken [lint] table is the CLI's to report; the editor
                // goes on with the default rules.
                let findings = raykit_lint::lint(&analysis, &settings.lint);
                Some(Analysed {
                    analysis,
                    findings,
                    policy,
                    data,
                })
            })
            .await;
            match finished {
                Ok(Some(analysed)) => {
                    self.publish(&uri, version, revision, Arc::new(analysed))
                        .await
                }
                // A newer edit made it stale; the next round takes that text.
                Ok(None) => {}
                Err(failure) => {
                    // Requests waiting for this revision get the analysis
                    // before it rather than none.
                    self.mark_analysed(&uri, revision);
                    let message = format!("analysis of {} failed: {failure}", uri.as_str());
                    self.client.log_message(MessageType::ERROR, message).await;
                }
            }
            match self.next_round(&uri) {
                Some(newer) => round = newer,
                None => return,
            }
        }
    }

    /// The document's version and text, unless an analysis of it runs or
    /// nothing changed since the last one: a task spawned for an edit may
    /// start after another task's analysis has taken that edit already.
    fn start_analysis(&self, uri: &Uri) -> Option<Round> {
        let mut state = self.state();
        let document = state.documents.get_mut(uri)?;
        if document.analysing || !document.analysis_wanted {
            return None;
        }
        document.analysing = true;
        Some(document.take_for_analysis())
    }

    /// After a round of analysis: the newer text to analyse, if any.
    fn next_round(&self, uri: &Uri) -> Option<Round> {
        let mut state = self.state();
        let document = state.documents.get_mut(uri)?;
        if !document.analysis_wanted {
            document.analysing = false;
            return None;
        }
        Some(document.take_for_analysis())
    }

    /// Requests waiting for `revision` of the document may go on.
    fn mark_analysed(&self, uri: &Uri, revision: u64) {
        if let Some(document) = self.state().documents.get(uri) {
            document.analysed.send_replace(revision);
        }
    }

    /// Waits until the document's analysis has caught up with every change
    /// sent before this request, so that no answer comes from older text.
    /// The protocol library drops a cancelled request's future, and the
    /// wait with it; a closed document ends it too.
    async fn caught_up(&self, uri: &Uri) {
        let (mut analysed, wanted) = {
            let state = self.state();
            let Some(document) = state.documents.get(uri) else {
                return;
            };
            (document.analysed.subscribe(), document.revision)
        };
        let _closed = analysed.wait_for(|revision| *revision >= wanted).await;
    }

    async fn publish(&self, uri: &Uri, version: i32, revision: u64, analysis: Arc<Analysed>) {
        let encoding = {
            let mut state = self.state();
            let encoding = state.encoding;
            match state.documents.get_mut(uri) {
                Some(document) => {
                    document.analysis = Some(analysis.clone());
                    document.analysed.send_replace(revision);
                }
                None => return,
            }
            encoding
        };
        let mut by_file: BTreeMap<FileId, Vec<Diagnostic>> = BTreeMap::new();
        by_file.entry(analysis.root).or_default();
        for diagnostic in &analysis.findings {
            by_file
                .entry(diagnostic.span.file)
                .or_default()
                .push(convert::diagnostic(&analysis, diagnostic, uri, encoding));
        }
        for (file, diagnostics) in by_file {
            if let Some(target) = convert::uri_of(&analysis, file, uri) {
                let version = (file == analysis.root).then_some(version);
                self.client
                    .publish_diagnostics(target, diagnostics, version)
                    .await;
            }
        }
    }
}

/// Runs a request's work so that a panic in it becomes an error response
/// instead of taking the server down.
fn guarded<T>(request: &str, work: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|payload| {
        let reason = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let mut error = jsonrpc::Error::internal_error();
        error.message = format!("raykit failed while answering {request}: {reason}").into();
        Err(error)
    })
}

impl LanguageServer for Backend {
    async fn initialize(&self, params: InitializeParams) -> Result<InitializeResult> {
        self.shared.initialize(params).await
    }

    async fn shutdown(&self) -> Result<()> {
        self.shared.shutdown().await
    }

    async fn did_open(&self, params: DidOpenTextDocumentParams) {
        self.shared.did_open(params).await
    }

    async fn did_change(&self, params: DidChangeTextDocumentParams) {
        self.shared.did_change(params).await
    }

    async fn did_change_configuration(&self, params: DidChangeConfigurationParams) {
        self.shared.did_change_configuration(params).await
    }

    async fn did_change_workspace_folders(&self, params: DidChangeWorkspaceFoldersParams) {
        self.shared.did_change_workspace_folders(params).await
    }

    async fn initialized(&self, params: InitializedParams) {
        self.shared.initialized(params).await
    }

    async fn did_change_watched_files(&self, params: DidChangeWatchedFilesParams) {
        self.shared.did_change_watched_files(params).await
    }

    async fn did_close(&self, params: DidCloseTextDocumentParams) {
        self.shared.did_close(params).await
    }

    async fn hover(&self, params: HoverParams) -> Result<Option<Hover>> {
        self.shared.hover(params).await
    }

    async fn goto_definition(
        &self,
        params: GotoDefinitionParams,
    ) -> Result<Option<GotoDefinitionResponse>> {
        self.shared.goto_definition(params).await
    }

    async fn references(&self, params: ReferenceParams) -> Result<Option<Vec<Location>>> {
        self.shared.references(params).await
    }

    async fn document_highlight(
        &self,
        params: DocumentHighlightParams,
    ) -> Result<Option<Vec<DocumentHighlight>>> {
        self.shared.document_highlight(params).await
    }

    async fn document_symbol(
        &self,
        params: DocumentSymbolParams,
    ) -> Result<Option<DocumentSymbolResponse>> {
        self.shared.document_symbol(params).await
    }

    async fn completion(&self, params: CompletionParams) -> Result<Option<CompletionResponse>> {
        self.shared.completion(params).await
    }

    async fn signature_help(&self, params: SignatureHelpParams) -> Result<Option<SignatureHelp>> {
        self.shared.signature_help(params).await
    }

    async fn inlay_hint(&self, params: InlayHintParams) -> Result<Option<Vec<InlayHint>>> {
        self.shared.inlay_hint(params).await
    }

    async fn prepare_rename(
        &self,
        params: TextDocumentPositionParams,
    ) -> Result<Option<PrepareRenameResponse>> {
        self.shared.prepare_rename(params).await
    }

    async fn rename(&self, params: RenameParams) -> Result<Option<WorkspaceEdit>> {
        self.shared.rename(params).await
    }

    async fn folding_range(&self, params: FoldingRangeParams) -> Result<Option<Vec<FoldingRange>>> {
        self.shared.folding_range(params).await
    }

    async fn selection_range(
        &self,
        params: SelectionRangeParams,
    ) -> Result<Option<Vec<SelectionRange>>> {
        self.shared.selection_range(params).await
    }

    async fn document_link(&self, params: DocumentLinkParams) -> Result<Option<Vec<DocumentLink>>> {
        self.shared.document_link(params).await
    }

    async fn document_color(&self, params: DocumentColorParams) -> Result<Vec<ColorInformation>> {
        self.shared.document_color(params).await
    }

    async fn color_presentation(
        &self,
        params: ColorPresentationParams,
    ) -> Result<Vec<ColorPresentation>> {
        self.shared.color_presentation(params).await
    }

    async fn code_action(&self, params: CodeActionParams) -> Result<Option<CodeActionResponse>> {
        self.shared.code_action(params).await
    }

    async fn symbol(
        &self,
        params: WorkspaceSymbolParams,
    ) -> Result<Option<WorkspaceSymbolResponse>> {
        self.shared.symbol(params).await
    }

    async fn formatting(&self, params: DocumentFormattingParams) -> Result<Option<Vec<TextEdit>>> {
        self.shared.formatting(params).await
    }

    async fn range_formatting(
        &self,
        params: DocumentRangeFormattingParams,
    ) -> Result<Option<Vec<TextEdit>>> {
        self.shared.range_formatting(params).await
    }

    async fn execute_command(
        &self,
        params: ExecuteCommandParams,
    ) -> Result<Option<serde_json::Value>> {
        self.shared.execute_command(params).await
    }

    async fn semantic_tokens_full(
        &self,
        params: SemanticTokensParams,
    ) -> Result<Option<SemanticTokensResult>> {
        self.shared.semantic_tokens_full(params).await
    }

    async fn semantic_tokens_full_delta(
        &self,
        params: SemanticTokensDeltaParams,
    ) -> Result<Option<SemanticTokensFullDeltaResult>> {
        self.shared.semantic_tokens_full_delta(params).await
    }
}
