//! Colour swatches and the colour picker.

use super::*;

impl Shared {
    pub(super) async fn document_color(
        &self,
        params: DocumentColorParams,
    ) -> Result<Vec<ColorInformation>> {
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

    pub(super) async fn color_presentation(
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
}
