//! Moving around a scene: hover, definitions, references, symbols,
//! folding, selection ranges and links.

use super::*;

impl Shared {
    pub(super) async fn hover(&self, params: HoverParams) -> Result<Option<Hover>> {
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

    pub(super) async fn goto_definition(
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

    pub(super) async fn references(
        &self,
        params: ReferenceParams,
    ) -> Result<Option<Vec<Location>>> {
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

    pub(super) async fn document_highlight(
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

    pub(super) async fn document_symbol(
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

    pub(super) async fn symbol(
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

    pub(super) async fn folding_range(
        &self,
        params: FoldingRangeParams,
    ) -> Result<Option<Vec<FoldingRange>>> {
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

    pub(super) async fn selection_range(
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

    pub(super) async fn document_link(
        &self,
        params: DocumentLinkParams,
    ) -> Result<Option<Vec<DocumentLink>>> {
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
