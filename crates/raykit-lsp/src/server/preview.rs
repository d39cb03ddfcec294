//! The preview command: the scene rendered as a PNG.

use super::*;

/// Cancels a preview render when its request goes away: answered, or
/// dropped by `$/cancelRequest`, which would otherwise leave the render
/// running on its blocking thread.
struct CancelOnDrop(raykit_render::CancelToken);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
    }
}

impl Shared {
    pub(super) async fn execute_command(
        self: &Arc<Self>,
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
        let shared = self.clone();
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
}

/// Renders a preview of an analysed scene; see [`PREVIEW_COMMAND`].
fn preview(
    analysed: &Analysed,
    size: &serde_json::Value,
    cancel: raykit_render::CancelToken,
) -> std::result::Result<serde_json::Value, raykit_render::RenderError> {
    use base64::Engine as _;
    let errors = listed(analysed, raykit_diagnostics::Severity::Error);
    let warnings = listed(analysed, raykit_diagnostics::Severity::Warning);
    if !errors.is_empty() {
        return Ok(serde_json::json!({ "png": null, "errors": errors, "warnings": warnings }));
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
        "warnings": warnings,
    }))
}

/// The findings of `severity` as the preview lists them under its picture:
/// `line N: message`, the file named when it is not the document itself.
fn listed(analysed: &Analysed, severity: raykit_diagnostics::Severity) -> Vec<String> {
    analysed
        .findings
        .iter()
        .filter(|finding| finding.severity == severity)
        .map(|finding| {
            let file = analysed.db.get(finding.span.file);
            let line = file.line_col(finding.span.start).line + 1;
            if finding.span.file == analysed.root {
                format!("line {line}: {}", finding.message)
            } else {
                format!("{}:{line}: {}", file.name, finding.message)
            }
        })
        .collect()
}
