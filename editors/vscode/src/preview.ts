// The preview panel: the thumbnail of the active scene, re-rendered by the
// server as the user types. The last good image stays up while a render
// runs or when the scene has errors, which are listed under it.
import * as vscode from "vscode";
import { LanguageClient } from "vscode-languageclient/node";

const DEBOUNCE_MS = 300;

interface PreviewAnswer {
  png: string | null;
  width?: number;
  height?: number;
  errors?: string[];
}

export class Preview {
  private panel: vscode.WebviewPanel | undefined;
  private timer: NodeJS.Timeout | undefined;
  private generation = 0;
  private lastImage: string | undefined;

  constructor(private readonly client: () => LanguageClient | undefined) {}

  show(context: vscode.ExtensionContext): void {
    if (this.panel) {
      this.panel.reveal(vscode.ViewColumn.Beside, true);
    } else {
      this.panel = vscode.window.createWebviewPanel("raykitPreview", "Raykit Preview", {
        viewColumn: vscode.ViewColumn.Beside,
        preserveFocus: true,
      });
      this.panel.onDidDispose(() => (this.panel = undefined), null, context.subscriptions);
    }
    this.schedule(0);
  }

  /// Called on every edit and editor switch; renders once typing pauses.
  schedule(delay = DEBOUNCE_MS): void {
    if (!this.panel) {
      return;
    }
    if (this.timer) {
      clearTimeout(this.timer);
    }
    this.timer = setTimeout(() => void this.render(), delay);
  }

  private async render(): Promise<void> {
    const editor = vscode.window.activeTextEditor;
    const client = this.client();
    if (!this.panel || !client || !editor || editor.document.languageId !== "rayshade") {
      return;
    }
    const generation = ++this.generation;
    this.draw([], "rendering…");
    let answer: PreviewAnswer;
    try {
      answer = await client.sendRequest("workspace/executeCommand", {
        command: "raykit.renderPreview",
        arguments: [editor.document.uri.toString(), { width: 256 }],
      });
    } catch (error) {
      // A newer edit cancelled this render; its own render follows.
      if (generation === this.generation) {
        this.draw([String(error)], "");
      }
      return;
    }
    if (generation !== this.generation) {
      return;
    }
    if (answer.png) {
      this.lastImage = answer.png;
    }
    this.draw(answer.errors ?? [], "");
  }

  private draw(errors: string[], status: string): void {
    if (!this.panel) {
      return;
    }
    const escape = (text: string) =>
      text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
    const image = this.lastImage
      ? `<img id="preview" alt="preview" src="data:image/png;base64,${this.lastImage}">`
      : "<p>No picture yet.</p>";
    const problems = errors.map((e) => `<li>${escape(e)}</li>`).join("");
    this.panel.webview.html = `<!DOCTYPE html>
<html><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline';">
<style>img { image-rendering: pixelated; width: 100%; max-width: 512px; } .errors { color: var(--vscode-errorForeground); }</style>
</head><body>${image}<ul class="errors">${problems}</ul><p>${escape(status)}</p></body></html>`;
  }
}
