// The preview panel: a picture of a scene, re-rendered by the server as the
// user types, at the panel's width times the screen's pixel ratio. Each
// edit gets a quick coarse pass first, then the full preview. Each document
// has its own picture: the panel follows the active editor, or stays on one
// document when pinned. A document's last good picture stays up while a
// render runs or when the scene has errors, which are listed under it with
// its warnings.
import * as crypto from "node:crypto";
import * as path from "node:path";
import * as vscode from "vscode";
import { LanguageClient } from "vscode-languageclient/node";

/// The pause after a keystroke before the picture is rendered anew.
const DEBOUNCE_MS = 30;
/// The coarse pass's share of the full width.
const COARSE = 4;

interface PreviewAnswer {
  png: string | null;
  width?: number;
  height?: number;
  errors?: string[];
  warnings?: string[];
}

/// What the panel shows of one document.
interface Picture {
  png?: string;
  /// The document version the picture shows, and which pass drew it.
  version?: number;
  pass?: "coarse" | "full";
  errors: string[];
  warnings: string[];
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
  /// The panel's width in device pixels, as its page reports it.
  private pixels = 256;

  constructor(private readonly client: () => LanguageClient | undefined) {}

  show(context: vscode.ExtensionContext): void {
    if (this.panel) {
      this.panel.reveal(vscode.ViewColumn.Beside, true);
    } else {
      this.panel = vscode.window.createWebviewPanel(
        "raykitPreview",
        "Raykit Preview",
        { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true },
        { enableScripts: true, retainContextWhenHidden: true },
      );
      this.panel.webview.html = page(crypto.randomBytes(16).toString("base64"));
      this.panel.webview.onDidReceiveMessage(
        (message: { width?: number }) => {
          const width = Math.round(Math.min(Math.max(message.width ?? 256, 16), 4096));
          // The page is (re)loaded: what it was sent before may be lost.
          this.draw("");
          if (width !== this.pixels) {
            this.pixels = width;
            this.schedule(0);
          }
        },
        null,
        context.subscriptions,
      );
      this.panel.onDidDispose(() => (this.panel = undefined), null, context.subscriptions);
    }
    this.shown = undefined;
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

  /// A coarse pass, then the full preview; a newer edit stops both.
  private async render(): Promise<void> {
    const client = this.client();
    const document = this.target();
    if (!this.panel || !client || !document) {
      return;
    }
    const key = document.uri.toString();
    const version = document.version;
    const generation = ++this.generation;
    this.shown = document.uri;
    for (const [pass, width] of [
      ["coarse", Math.max(16, Math.round(this.pixels / COARSE))],
      ["full", this.pixels],
    ] as const) {
      const picture = this.pictures.get(key) ?? { errors: [], warnings: [] };
      try {
        const answer: PreviewAnswer = await client.sendRequest("workspace/executeCommand", {
          command: "raykit.renderPreview",
          arguments: [key, { width }],
        });
        if (answer.png) {
          picture.png = answer.png;
          picture.version = version;
          picture.pass = pass;
        }
        picture.errors = answer.errors ?? [];
        picture.warnings = answer.warnings ?? [];
      } catch (error) {
        // A newer edit cancelled this render; its own render follows.
        if (generation !== this.generation) {
          return;
        }
        picture.errors = [String(error)];
      }
      this.pictures.set(key, picture);
      if (generation !== this.generation) {
        return;
      }
      if (this.shown?.toString() === key) {
        this.draw(pass === "coarse" ? "rendering…" : "");
      }
      if (picture.errors.length > 0) {
        return;
      }
    }
  }

  private draw(status: string): void {
    if (!this.panel || !this.shown) {
      return;
    }
    const key = this.shown.toString();
    const picture = this.pictures.get(key) ?? { errors: [], warnings: [] };
    const name = path.basename(this.shown.fsPath);
    this.panel.title = `Raykit Preview: ${name}${this.pinned ? " (pinned)" : ""}`;
    void this.panel.webview.postMessage({ document: key, name, status, ...picture });
  }
}

/// The panel's page: it reports its width in device pixels, and shows each
/// picture it is sent at its own size in CSS pixels, sharp on any screen.
function page(nonce: string): string {
  return `<!DOCTYPE html>
<html><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'nonce-${nonce}';">
<style>img { max-width: 100%; } .errors { color: var(--vscode-errorForeground); } .warnings { color: var(--vscode-editorWarning-foreground); }</style>
</head><body>
<div id="picture"><p>No picture yet.</p></div>
<ul class="errors" id="errors"></ul><ul class="warnings" id="warnings"></ul><p id="status"></p>
<script nonce="${nonce}">
const vscode = acquireVsCodeApi();
const report = () => vscode.postMessage({ width: document.body.clientWidth * window.devicePixelRatio });
window.addEventListener("resize", report);
report();
const list = (id, items) => {
  const element = document.getElementById(id);
  element.replaceChildren(...(items ?? []).map((text) => {
    const item = document.createElement("li");
    item.textContent = text;
    return item;
  }));
};
window.addEventListener("message", (event) => {
  const shown = event.data;
  const picture = document.getElementById("picture");
  if (shown.png) {
    let image = document.getElementById("preview");
    if (!image) {
      image = document.createElement("img");
      image.id = "preview";
      picture.replaceChildren(image);
    }
    image.alt = "preview of " + shown.name;
    image.dataset.document = shown.document;
    image.dataset.version = String(shown.version);
    image.dataset.pass = shown.pass;
    image.onload = () => { image.style.width = (image.naturalWidth / window.devicePixelRatio) + "px"; };
    image.src = "data:image/png;base64," + shown.png;
  } else {
    const note = document.createElement("p");
    note.textContent = "No picture of " + shown.name + " yet.";
    picture.replaceChildren(note);
  }
  list("errors", shown.errors);
  list("warnings", shown.warnings);
  document.getElementById("status").textContent = shown.status;
});
</script>
</body></html>`;
}
