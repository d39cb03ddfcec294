// The raykit extension: finds the raykit binary, starts `raykit lsp` and
// restarts it with a back-off when it dies. Everything about the language
// comes from the server.
import { execFile } from "node:child_process";
import { existsSync } from "node:fs";
import * as path from "node:path";
import * as vscode from "vscode";
import {
  CloseAction,
  ErrorAction,
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
} from "vscode-languageclient/node";
import { Preview } from "./preview";

const MINIMUM_VERSION = [0, 1, 0];
const RESTART_DELAYS_MS = [500, 2000, 8000, 30000];

let client: LanguageClient | undefined;
let crashes = 0;
/// Where the extension is installed: a platform package carries the server
/// as server/raykit (see scripts/package.mjs).
let extensionPath = "";

/// The raykit binary and where it came from: `raykit.path` when set, else
/// the one packaged with the extension, else `raykit` on PATH.
function binary(): { command: string; source: string } {
  const configured = vscode.workspace.getConfiguration("raykit").get<string>("path", "").trim();
  if (configured) {
    return { command: configured, source: "the raykit.path setting" };
  }
  const bundled = path.join(extensionPath, "server", process.platform === "win32" ? "raykit.exe" : "raykit");
  if (extensionPath && existsSync(bundled)) {
    return { command: bundled, source: "the binary packaged with the extension" };
  }
  return { command: "raykit", source: "PATH" };
}

function versionOf(command: string): Promise<number[]> {
  return new Promise((resolve, reject) => {
    execFile(command, ["--version"], (error, stdout) => {
      if (error) {
        reject(error);
        return;
      }
      const match = /(\d+)\.(\d+)\.(\d+)/.exec(stdout);
      resolve(match ? match.slice(1).map(Number) : [0, 0, 0]);
    });
  });
}

function olderThan(version: number[], minimum: number[]): boolean {
  for (let i = 0; i < minimum.length; i++) {
    if (version[i] !== minimum[i]) {
      return version[i] < minimum[i];
    }
  }
  return false;
}

async function start(output: vscode.LogOutputChannel): Promise<void> {
  const { command, source } = binary();
  output.info(`raykit: using ${command} (${source})`);
  let version: number[];
  try {
    version = await versionOf(command);
  } catch {
    void vscode.window.showErrorMessage(
      `Raykit: \`${command}\` was not found. Install raykit (\`pip install raykit\` from the wheel, or \`cargo install --path crates/raykit-cli --locked\`), or set "raykit.path" to it.`,
    );
    return;
  }
  if (olderThan(version, MINIMUM_VERSION)) {
    void vscode.window.showErrorMessage(
      `Raykit: \`${command}\` is version ${version.join(".")}; this extension needs ${MINIMUM_VERSION.join(".")} or later.`,
    );
    return;
  }
  const serverOptions: ServerOptions = { command, args: ["lsp"] };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ language: "rayshade" }],
    outputChannel: output,
    // The server reads raykit.toml itself on every analysis; these keep the
    // editor's own settings (inlay hint kinds) in step.
    initializationOptions: vscode.workspace.getConfiguration("raykit"),
    synchronize: {
      configurationSection: "raykit",
      fileEvents: vscode.workspace.createFileSystemWatcher("**/raykit.toml"),
    },
    errorHandler: {
      error: () => ({ action: ErrorAction.Continue }),
      closed: () => {
        const delay = RESTART_DELAYS_MS[Math.min(crashes, RESTART_DELAYS_MS.length - 1)];
        crashes += 1;
        output.appendLine(`raykit lsp stopped; restarting in ${delay} ms`);
        setTimeout(() => void restart(output), delay);
        return { action: CloseAction.DoNotRestart };
      },
    },
  };
  client = new LanguageClient("raykit", "Raykit", serverOptions, clientOptions);
  await client.start();
}

async function restart(output: vscode.LogOutputChannel): Promise<void> {
  const old = client;
  client = undefined;
  if (old) {
    await old.dispose().catch(() => undefined);
  }
  await start(output);
}

async function renderToPng(output: vscode.LogOutputChannel): Promise<void> {
  const document = vscode.window.activeTextEditor?.document;
  if (!document || document.languageId !== "rayshade") {
    void vscode.window.showErrorMessage("Raykit: open a Rayshade scene first.");
    return;
  }
  const target = await vscode.window.showSaveDialog({
    defaultUri: vscode.Uri.file(document.uri.fsPath.replace(/\.ray$/, ".png")),
    filters: { "PNG image": ["png"] },
  });
  if (!target) {
    return;
  }
  await document.save();
  execFile(
    binary().command,
    ["render", document.uri.fsPath, "-o", target.fsPath],
    { cwd: path.dirname(document.uri.fsPath) },
    (error, _stdout, stderr) => {
      if (error) {
        output.error(stderr);
        void vscode.window.showErrorMessage(`Raykit: the render failed: ${stderr.split("\n")[0]}`);
      } else {
        void vscode.window.showInformationMessage(`Raykit: wrote ${target.fsPath}`);
      }
    },
  );
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  extensionPath = context.extensionPath;
  const output = vscode.window.createOutputChannel("Raykit", { log: true });
  const preview = new Preview(() => client);
  context.subscriptions.push(
    output,
    vscode.commands.registerCommand("raykit.showPreview", () => preview.show(context)),
    vscode.commands.registerCommand("raykit.togglePreviewPin", () => preview.togglePin()),
    vscode.workspace.onDidCloseTextDocument((document) => preview.forget(document)),
    // Diagnostics link to `raykit-rule:NAME`; the server explains the rule.
    vscode.workspace.registerTextDocumentContentProvider("raykit-rule", {
      provideTextDocumentContent: (uri) =>
        client?.sendRequest<string>("raykit/ruleExplanation", { name: uri.path }) ?? "The raykit server is not running.",
    }),
    vscode.commands.registerCommand("raykit.renderToPng", () => renderToPng(output)),
    vscode.workspace.onDidChangeTextDocument((event) => {
      if (event.document.languageId === "rayshade") {
        preview.schedule();
      }
    }),
    vscode.window.onDidChangeActiveTextEditor(() => preview.schedule(0)),
    vscode.commands.registerCommand("raykit.restartServer", () => {
      crashes = 0;
      return restart(output);
    }),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration("raykit.path")) {
        void restart(output);
      }
    }),
  );
  await start(output);
}

export async function deactivate(): Promise<void> {
  await client?.stop();
}
