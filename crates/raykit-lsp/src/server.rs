use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use raykit_analysis::{analyze_unless, Analysis};
use raykit_ide::{
    CompletionKind as IdeCompletionKind, InlayKind, SemanticKind, Symbol,
    SymbolKind as IdeSymbolKind,
};
use raykit_span::{Encoding, FileId, LineCol, LineIndex, Span};
use tower_lsp_server::jsonrpc::{self, Result};
use tower_lsp_server::ls_types::*;
use tower_lsp_server::{Client, LanguageServer};

use crate::confine::{self, ConfinedLoader, ReadPolicy};
use crate::convert;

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

/// Cancels a preview render when its request goes away: answered, or
/// dropped by `$/cancelRequest`, which would otherwise leave the render
/// running on its blocking thread.
struct CancelOnDrop(raykit_render::CancelToken);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
    }
}

/// Which kinds of inlay hints the user wants (`inlayHints.parameters` and
/// `inlayHints.values` in the initialization options or the `raykit`
/// settings section).
#[derive(Clone, Copy)]
struct InlayChoice {
    parameters: bool,
    values: bool,
}

impl InlayChoice {
    fn update(&mut self, settings: &serde_json::Value) {
        let hints = &settings["inlayHints"];
        if let Some(on) = hints["parameters"].as_bool() {
            self.parameters = on;
        }
        if let Some(on) = hints["values"].as_bool() {
            self.values = on;
        }
    }

    fn wants(self, kind: InlayKind) -> bool {
        match kind {
            InlayKind::Parameter => self.parameters,
            InlayKind::Value => self.values,
        }
    }
}

/// What the editor's own settings add to `raykit.toml`: include
/// directories and defines (after the file's, as `-I` and `-D` on the
/// command line), and whether reads may leave the workspace.
#[derive(Clone, Default)]
struct EditorPreprocess {
    include_dirs: Vec<PathBuf>,
    defines: Vec<String>,
    reads_anywhere: bool,
}

impl EditorPreprocess {
    /// What the editor lays over `raykit.toml`, as `-I` and `-D` would.
    fn overrides(&self) -> raykit_settings::Overrides {
        raykit_settings::Overrides {
            include_dirs: self.include_dirs.clone(),
            defines: self.defines.clone(),
            ..raykit_settings::Overrides::default()
        }
    }

    fn update(&mut self, settings: &serde_json::Value) {
        let strings = |key: &str| {
            settings[key].as_array().map(|values| {
                values
                    .iter()
                    .filter_map(|v| v.as_str().map(str::to_owned))
                    .collect::<Vec<_>>()
            })
        };
        if let Some(dirs) = strings("includeDirs") {
            self.include_dirs = dirs.into_iter().map(Into::into).collect();
        }
        if let Some(defines) = strings("defines") {
            self.defines = defines;
        }
        if let Some(anywhere) = settings[confine::ALLOW_OUTSIDE_SETTING].as_bool() {
            self.reads_anywhere = anywhere;
        }
    }

    /// Where an analysis of the document at `path` may read.
    fn read_policy(&self, workspace: &[PathBuf], path: Option<&Path>) -> ReadPolicy {
        let folders = workspace.iter().chain(&self.include_dirs);
        ReadPolicy::new(folders.map(PathBuf::as_path), path, self.reads_anywhere)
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

fn semantic_type(kind: SemanticKind) -> u32 {
    SemanticKind::ALL
        .iter()
        .position(|k| *k == kind)
        .unwrap_or(0) as u32
}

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

    /// Analyses the document in a task of its own. A notification's
    /// handler must not wait for that: the protocol library runs only a
    /// few handlers at once, and requests would queue behind analyses.
    fn analyze_in_background(&self, uri: Uri) {
        let shared = self.shared.clone();
        tokio::spawn(async move { shared.analyze_and_publish(uri).await });
    }

    /// Analyses every open document again, for a change outside them.
    fn reanalyze_all(&self) {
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

    fn remember_tokens(&self, uri: &Uri, tokens: &[SemanticToken]) -> String {
        let mut state = self.state();
        state.next_result_id += 1;
        let id = state.next_result_id.to_string();
        state
            .sent_tokens
            .insert(uri.clone(), (id.clone(), tokens.to_vec()));
        id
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

/// Renders a preview of an analysed scene; see [`PREVIEW_COMMAND`].
fn preview(
    analysed: &Analysed,
    size: &serde_json::Value,
    cancel: raykit_render::CancelToken,
) -> std::result::Result<serde_json::Value, raykit_render::RenderError> {
    use base64::Engine as _;
    let errors: Vec<String> = analysed
        .findings
        .iter()
        .filter(|finding| finding.is_error())
        .map(|finding| finding.message.clone())
        .collect();
    if !errors.is_empty() {
        return Ok(serde_json::json!({ "png": null, "errors": errors }));
    }
    let scene = &analysed.scene.scene;
    let [screen_x, screen_y] = scene.render.screen.value.map(|v| v.max(1) as u32);
    let dimension = |key: &str| size[key].as_u64().map(|v| v.clamp(1, 4096) as u32);
    let width = dimension("width").unwrap_or(256);
    let height = dimension("height").unwrap_or_else(|| {
        (u64::from(width) * u64::from(screen_y) / u64::from(screen_x)).max(1) as u32
    });
    let resources = raykit_render::Resources::new(analysed.data.clone());
    let refused = confine::refused_data_files(scene, &resources, &analysed.policy);
    if !refused.is_empty() {
        return Ok(serde_json::json!({ "png": null, "errors": refused }));
    }
    let options = raykit_render::RenderOptions {
        size: Some([width, height]),
        preview: true,
        resources,
        cancel,
        ..raykit_render::RenderOptions::default()
    };
    let rendered = raykit_render::render(scene, &options, &|_, _| {})?;
    let png = rendered.image.encode_png().map_err(|reason| {
        raykit_render::RenderError::Invalid(vec![raykit_diagnostics::Diagnostic::error(
            "preview",
            Span::default(),
            reason,
        )])
    })?;
    Ok(serde_json::json!({
        "png": base64::engine::general_purpose::STANDARD.encode(png),
        "width": rendered.image.width,
        "height": rendered.image.height,
    }))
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

/// Applies one change to `text`: a range replacement, or the whole text.
fn apply_change(text: &mut String, change: TextDocumentContentChangeEvent, encoding: Encoding) {
    let Some(range) = change.range else {
        *text = change.text;
        return;
    };
    let lines = LineIndex::new(text);
    let offset = |position: Position| {
        lines.offset(
            text,
            LineCol {
                line: position.line,
                col: position.character,
            },
            encoding,
        ) as usize
    };
    let (start, end) = (offset(range.start), offset(range.end));
    let (start, end) = (start.min(end), start.max(end));
    text.replace_range(start..end, &change.text);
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

fn symbol_kind(kind: IdeSymbolKind) -> SymbolKind {
    match kind {
        IdeSymbolKind::Camera => SymbolKind::PROPERTY,
        IdeSymbolKind::Light => SymbolKind::EVENT,
        IdeSymbolKind::Surface => SymbolKind::STRUCT,
        IdeSymbolKind::Object => SymbolKind::CLASS,
        IdeSymbolKind::Aggregate => SymbolKind::NAMESPACE,
        IdeSymbolKind::Variable => SymbolKind::VARIABLE,
    }
}

fn document_symbol(snapshot: &Snapshot, symbol: &Symbol) -> DocumentSymbol {
    #[allow(deprecated, reason = "the protocol requires the field to be present")]
    DocumentSymbol {
        name: symbol.name.clone(),
        detail: symbol.detail.clone(),
        kind: symbol_kind(symbol.kind),
        tags: None,
        deprecated: None,
        range: snapshot.range(symbol.span),
        selection_range: snapshot.range(symbol.selection),
        children: Some(
            symbol
                .children
                .iter()
                .map(|c| document_symbol(snapshot, c))
                .collect(),
        ),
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

impl LanguageServer for Backend {
    async fn initialize(&self, params: InitializeParams) -> Result<InitializeResult> {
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

    async fn shutdown(&self) -> Result<()> {
        self.shut_down.store(true, Ordering::Relaxed);
        Ok(())
    }

    async fn did_open(&self, params: DidOpenTextDocumentParams) {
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

    async fn did_change(&self, params: DidChangeTextDocumentParams) {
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

    async fn did_change_configuration(&self, params: DidChangeConfigurationParams) {
        {
            let mut state = self.state();
            state.inlay.update(&params.settings["raykit"]);
            state.preprocess.update(&params.settings["raykit"]);
            self.settings.set_overrides(state.preprocess.overrides());
        }
        self.reanalyze_all();
    }

    async fn did_change_workspace_folders(&self, params: DidChangeWorkspaceFoldersParams) {
        {
            let mut state = self.state();
            let removed: Vec<PathBuf> = folder_paths(&params.event.removed).collect();
            state.workspace.retain(|folder| !removed.contains(folder));
            state.workspace.extend(folder_paths(&params.event.added));
        }
        self.reanalyze_all();
    }

    /// After initialization: ask to hear of changes to any `raykit.toml`,
    /// where the client lets the server ask.
    async fn initialized(&self, _params: InitializedParams) {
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

    /// A `raykit.toml` (or an included file) changed on disk: its settings
    /// are read again, and every open document analysed again.
    async fn did_change_watched_files(&self, params: DidChangeWatchedFilesParams) {
        for change in &params.changes {
            if let Some(path) = change.uri.to_file_path() {
                self.settings.forget(&path);
            }
        }
        self.reanalyze_all();
    }

    async fn did_close(&self, params: DidCloseTextDocumentParams) {
        let uri = params.text_document.uri;
        {
            let mut state = self.state();
            state.documents.remove(&uri);
            state.sent_tokens.remove(&uri);
        }
        self.client.publish_diagnostics(uri, Vec::new(), None).await;
    }

    async fn hover(&self, params: HoverParams) -> Result<Option<Hover>> {
        self.caught_up(&params.text_document_position_params.text_document.uri)
            .await;
        guarded("hover", || {
            let position = params.text_document_position_params;
            let Some(snapshot) = self.snapshot(&position.text_document.uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            Ok(
                raykit_ide::hover(&snapshot.analysis, snapshot.analysis.root, offset).map(
                    |hover| Hover {
                        contents: HoverContents::Markup(MarkupContent {
                            kind: MarkupKind::Markdown,
                            value: hover.markdown,
                        }),
                        range: Some(snapshot.range(hover.span)),
                    },
                ),
            )
        })
    }

    async fn goto_definition(
        &self,
        params: GotoDefinitionParams,
    ) -> Result<Option<GotoDefinitionResponse>> {
        self.caught_up(&params.text_document_position_params.text_document.uri)
            .await;
        guarded("goto_definition", || {
            let position = params.text_document_position_params;
            let uri = position.text_document.uri;
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            Ok(
                raykit_ide::definition(&snapshot.analysis, snapshot.analysis.root, offset)
                    .and_then(|span| snapshot.location(span, &uri))
                    .map(GotoDefinitionResponse::Scalar),
            )
        })
    }

    async fn references(&self, params: ReferenceParams) -> Result<Option<Vec<Location>>> {
        self.caught_up(&params.text_document_position.text_document.uri)
            .await;
        guarded("references", || {
            let position = params.text_document_position;
            let uri = position.text_document.uri;
            let Some(snapshot) = self.snapshot(&uri) else {
                return Ok(None);
            };
            let offset = snapshot.root_offset(position.position);
            let spans = raykit_ide::references(
                &snapshot.analysis,
                snapshot.analysis.root,
                offset,
                params.context.include_declaration,
            );
            Ok(Some(
                spans
                    .into_iter()
                    .filter_map(|span| snapshot.location(span, &uri))
                    .collect(),
            ))
        })
    }

    async fn document_highlight(
        &self,
        params: DocumentHighlightParams,
    ) -> Result<Option<Vec<DocumentHighlight>>> {
        self.caught_up(&params.text_document_position_params.text_document.uri)
            .await;
        guarded("document_highlight", || {
            let position = params.text_document_position_params;
            let Some(snapshot) = self.snapshot(&position.text_document.uri) else {
                return Ok(None);
            };
            let root = snapshot.analysis.root;
            let offset = snapshot.root_offset(position.position);
            let spans = raykit_ide::references(&snapshot.analysis, root, offset, true);
            Ok(Some(
                spans
                    .into_iter()
                    .filter(|span| span.file == root)
                    .map(|span| DocumentHighlight {
                        range: snapshot.range(span),
                        kind: None,
                    })
                    .collect(),
            ))
        })
    }

    async fn document_symbol(
        &self,
        params: DocumentSymbolParams,
    ) -> Result<Option<DocumentSymbolResponse>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("document_symbol", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let symbols = raykit_ide::document_symbols(&snapshot.analysis);
            Ok(Some(DocumentSymbolResponse::Nested(
                symbols
                    .iter()
                    .map(|symbol| document_symbol(&snapshot, symbol))
                    .collect(),
            )))
        })
    }

    async fn completion(&self, params: CompletionParams) -> Result<Option<CompletionResponse>> {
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

    async fn signature_help(&self, params: SignatureHelpParams) -> Result<Option<SignatureHelp>> {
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

    async fn inlay_hint(&self, params: InlayHintParams) -> Result<Option<Vec<InlayHint>>> {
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

    async fn prepare_rename(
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

    async fn rename(&self, params: RenameParams) -> Result<Option<WorkspaceEdit>> {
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

    async fn folding_range(&self, params: FoldingRangeParams) -> Result<Option<Vec<FoldingRange>>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("folding_range", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let folds = raykit_ide::folding_ranges(&snapshot.analysis)
                .into_iter()
                .map(|fold| {
                    let range = snapshot.range(fold.span);
                    FoldingRange {
                        start_line: range.start.line,
                        end_line: range.end.line,
                        kind: Some(match fold.kind {
                            raykit_ide::FoldKind::Region => FoldingRangeKind::Region,
                            raykit_ide::FoldKind::Comment => FoldingRangeKind::Comment,
                        }),
                        ..FoldingRange::default()
                    }
                })
                .collect();
            Ok(Some(folds))
        })
    }

    async fn selection_range(
        &self,
        params: SelectionRangeParams,
    ) -> Result<Option<Vec<SelectionRange>>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("selection_range", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let root = snapshot.analysis.root;
            let ranges = params
                .positions
                .into_iter()
                .map(|position| {
                    let offset = snapshot.root_offset(position);
                    let spans = raykit_ide::selection_ranges(&snapshot.analysis, root, offset);
                    // Built outermost first, so each range can own its parent.
                    spans
                        .into_iter()
                        .rev()
                        .fold(None, |parent: Option<SelectionRange>, span| {
                            Some(SelectionRange {
                                range: snapshot.range(span),
                                parent: parent.map(Box::new),
                            })
                        })
                })
                .map(|range| {
                    range.unwrap_or(SelectionRange {
                        range: Range::default(),
                        parent: None,
                    })
                })
                .collect();
            Ok(Some(ranges))
        })
    }

    async fn document_link(&self, params: DocumentLinkParams) -> Result<Option<Vec<DocumentLink>>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("document_link", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(None);
            };
            let links = raykit_ide::document_links(&snapshot.analysis)
                .into_iter()
                .filter_map(|link| {
                    Some(DocumentLink {
                        range: snapshot.range(link.span),
                        target: Some(Uri::from_file_path(&link.target)?),
                        tooltip: Some(link.target.display().to_string()),
                        data: None,
                    })
                })
                .collect();
            Ok(Some(links))
        })
    }

    async fn document_color(&self, params: DocumentColorParams) -> Result<Vec<ColorInformation>> {
        self.caught_up(&params.text_document.uri).await;
        guarded("document_color", || {
            let Some(snapshot) = self.snapshot(&params.text_document.uri) else {
                return Ok(Vec::new());
            };
            let colors = raykit_ide::document_colors(&snapshot.analysis)
                .into_iter()
                .map(|swatch| {
                    let [red, green, blue] = swatch.rgb.map(|c| c.clamp(0.0, 1.0) as f32);
                    ColorInformation {
                        range: snapshot.range(swatch.span),
                        color: Color {
                            red,
                            green,
                            blue,
                            alpha: 1.0,
                        },
                    }
                })
                .collect();
            Ok(colors)
        })
    }

    async fn color_presentation(
        &self,
        params: ColorPresentationParams,
    ) -> Result<Vec<ColorPresentation>> {
        guarded("color_presentation", || {
            let color = params.color;
            let text = raykit_ide::color_text([color.red, color.green, color.blue].map(f64::from));
            Ok(vec![ColorPresentation {
                label: text.clone(),
                text_edit: Some(TextEdit::new(params.range, text)),
                additional_text_edits: None,
            }])
        })
    }

    async fn code_action(&self, params: CodeActionParams) -> Result<Option<CodeActionResponse>> {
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

    async fn symbol(
        &self,
        params: WorkspaceSymbolParams,
    ) -> Result<Option<WorkspaceSymbolResponse>> {
        guarded("symbol", || {
            let query = params.query.to_lowercase();
            let open: Vec<(Uri, Arc<Analysed>)> = {
                let state = self.state();
                state
                    .documents
                    .iter()
                    .filter_map(|(uri, document)| Some((uri.clone(), document.analysis.clone()?)))
                    .collect()
            };
            let encoding = self.state().encoding;
            let mut found = Vec::new();
            for (uri, analysis) in open {
                let snapshot = Snapshot { analysis, encoding };
                let mut stack = raykit_ide::document_symbols(&snapshot.analysis);
                while let Some(symbol) = stack.pop() {
                    if symbol.name.to_lowercase().contains(&query) {
                        #[allow(
                            deprecated,
                            reason = "the protocol requires the field to be present"
                        )]
                        found.push(SymbolInformation {
                            name: symbol.name.clone(),
                            kind: symbol_kind(symbol.kind),
                            tags: None,
                            deprecated: None,
                            location: Location::new(uri.clone(), snapshot.range(symbol.selection)),
                            container_name: None,
                        });
                    }
                    stack.extend(symbol.children);
                }
            }
            Ok(Some(WorkspaceSymbolResponse::Flat(found)))
        })
    }

    async fn formatting(&self, params: DocumentFormattingParams) -> Result<Option<Vec<TextEdit>>> {
        self.format_document(&params.text_document.uri, None, &params.options)
    }

    async fn range_formatting(
        &self,
        params: DocumentRangeFormattingParams,
    ) -> Result<Option<Vec<TextEdit>>> {
        self.format_document(
            &params.text_document.uri,
            Some(params.range),
            &params.options,
        )
    }

    async fn execute_command(
        &self,
        params: ExecuteCommandParams,
    ) -> Result<Option<serde_json::Value>> {
        if params.command != PREVIEW_COMMAND {
            return Err(jsonrpc::Error::invalid_params(format!(
                "no command `{}`",
                params.command
            )));
        }
        let uri: Uri = params
            .arguments
            .first()
            .and_then(|uri| uri.as_str())
            .and_then(|uri| uri.parse().ok())
            .ok_or_else(|| {
                jsonrpc::Error::invalid_params("the first argument must be a document URI")
            })?;
        let size = params.arguments.get(1).cloned().unwrap_or_default();
        // The preview draws the text as it is, every edit sent before it.
        self.caught_up(&uri).await;
        let (analysis, cancel) = {
            let mut state = self.state();
            let Some(analysis) = state
                .documents
                .get(&uri)
                .and_then(|document| document.analysis.clone())
            else {
                return Err(jsonrpc::Error::invalid_params(
                    "that document is not open, or not analysed yet",
                ));
            };
            // One preview at a time, of any document: each holds one of the
            // few handlers the protocol library runs at once.
            for older in state
                .documents
                .values_mut()
                .filter_map(|d| d.preview.take())
            {
                older.cancel();
            }
            let cancel = raykit_render::CancelToken::default();
            if let Some(document) = state.documents.get_mut(&uri) {
                document.preview = Some(cancel.clone());
            }
            (analysis, cancel)
        };
        let _cancel_when_dropped = CancelOnDrop(cancel.clone());
        let shared = self.shared.clone();
        let rendered = tokio::task::spawn_blocking(move || {
            let _turn = shared
                .rendering
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner());
            preview(&analysis, &size, cancel)
        })
        .await;
        match rendered {
            Ok(Ok(answer)) => Ok(Some(answer)),
            Ok(Err(raykit_render::RenderError::Cancelled)) => {
                Err(jsonrpc::Error::request_cancelled())
            }
            Ok(Err(raykit_render::RenderError::Invalid(problems))) => Ok(Some(serde_json::json!({
                "png": null,
                "errors": problems.iter().map(|d| d.message.clone()).collect::<Vec<_>>(),
            }))),
            Err(failure) => Err(jsonrpc::Error {
                message: format!("the preview failed: {failure}").into(),
                ..jsonrpc::Error::internal_error()
            }),
        }
    }

    async fn semantic_tokens_full(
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

    async fn semantic_tokens_full_delta(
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
