// The preview panel: a thumbnail of a scene, re-rendered by the server as
// the user types. Each document has its own picture: the panel follows the
// active editor, or stays on one document when pinned. A document's last
// good picture stays up while a render runs or when the scene has errors,
// which are listed under it.
import * as path from "node:path";
import * as vscode from "vscode";
import { LanguageClient } from "vscode-languageclient/node";

const DEBOUNCE_MS = 300;

interface PreviewAnswer {
  png: string | null;
  width?: number;
  height?: number;
  errors?: string[];
}

/// What the panel shows of one document.
interface Picture {
  png?: string;
  errors: string[];
}

export class Preview {
  private panel: vscode.WebviewPanel | undefined;
  private timer: NodeJS.Timeout | undefined;
  private generation = 0;
  private readonly pictures = new Map<string, Picture>();
  /// The document the panel stays on, when pinned.
  private pinned: vscode.Uri | undefined;
  /// The document the panel shows now.
  private shown: vscode.Uri | undefined;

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

  /// Pins the panel to the active scene, or unpins it.
  togglePin(): void {
    this.pinned = this.pinned ? undefined : this.activeScene()?.uri;
    this.schedule(0);
  }

  /// A closed document's picture is let go.
  forget(document: vscode.TextDocument): void {
    this.pictures.delete(document.uri.toString());
  }

  /// Called on every edit and editor switch: shows the target document's
  /// own picture at once, and renders it anew once typing pauses.
  schedule(delay = DEBOUNCE_MS): void {
    if (!this.panel) {
      return;
    }
    const target = this.target();
    if (target && target.uri.toString() !== this.shown?.toString()) {
      this.shown = target.uri;
      this.draw("");
    }
    if (this.timer) {
      clearTimeout(this.timer);
    }
    this.timer = setTimeout(() => void this.render(), delay);
  }

  private activeScene(): vscode.TextDocument | undefined {
    const document = vscode.window.activeTextEditor?.document;
    return document?.languageId === "rayshade" ? document : undefined;
  }

  /// The document to show: the pinned one, else the active scene, else
  /// the one shown already.
  private target(): vscode.TextDocument | undefined {
    const wanted = this.pinned ?? this.activeScene()?.uri ?? this.shown;
    return vscode.workspace.textDocuments.find((d) => d.uri.toString() === wanted?.toString());
  }

  private async render(): Promise<void> {
    const client = this.client();
    const document = this.target();
    if (!this.panel || !client || !document) {
      return;
    }
    const key = document.uri.toString();
    const generation = ++this.generation;
    this.shown = document.uri;
    this.draw("rendering…");
    const picture = this.pictures.get(key) ?? { errors: [] };
    try {
      const answer: PreviewAnswer = await client.sendRequest("workspace/executeCommand", {
        command: "raykit.renderPreview",
        arguments: [key, { width: 256 }],
      });
      picture.png = answer.png ?? picture.png;
      picture.errors = answer.errors ?? [];
    } catch (error) {
      // A newer edit cancelled this render; its own render follows.
      if (generation !== this.generation) {
        return;
      }
      picture.errors = [String(error)];
    }
    this.pictures.set(key, picture);
    if (generation === this.generation && this.shown?.toString() === key) {
      this.draw("");
    }
  }

  private draw(status: string): void {
    if (!this.panel || !this.shown) {
      return;
    }
    const key = this.shown.toString();
    const picture = this.pictures.get(key) ?? { errors: [] };
    const name = path.basename(this.shown.fsPath);
    this.panel.title = `Raykit Preview: ${name}${this.pinned ? " (pinned)" : ""}`;
    const escape = (text: string) =>
      text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;").replace(/"/g, "&quot;");
    const image = picture.png
      ? `<img id="preview" alt="preview of ${escape(name)}" data-document="${escape(key)}" src="data:image/png;base64,${picture.png}">`
      : `<p>No picture of ${escape(name)} yet.</p>`;
    const problems = picture.errors.map((e) => `<li>${escape(e)}</li>`).join("");
    this.panel.webview.html = `<!DOCTYPE html>
<html><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline';">
<style>img { image-rendering: pixelated; width: 100%; max-width: 512px; } .errors { color: var(--vscode-errorForeground); }</style>
</head><body>${image}<ul class="errors">${problems}</ul><p>${escape(status)}</p></body></html>`;
  }
}
