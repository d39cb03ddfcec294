// The extension in a real VS Code workbench: code-server with the packaged
// .vsix installed, driven by Playwright in Debian's Chromium. Checks the
// error squiggle, the hover on `fov`, the colour swatches and the preview
// panel's image, and saves a screenshot.
//
//   CODE_SERVER=... [VSIX=...] node test/workbench.mjs out/screenshot.png
// The extension is to find raykit itself: packaged with it (a platform
// .vsix) or on PATH.
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, mkdirSync, writeFileSync, cpSync, readdirSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = path.dirname(fileURLToPath(import.meta.url));
const codeServer = process.env.CODE_SERVER;
const screenshot = process.argv[2] ?? path.join(tmpdir(), "raykit-workbench.png");
const port = 18000 + (process.pid % 1000);

const root = mkdtempSync(path.join(tmpdir(), "raykit-workbench-"));
const extensions = path.join(root, "extensions");
const userData = path.join(root, "user");
const workspace = path.join(root, "workspace");
mkdirSync(path.join(userData, "User"), { recursive: true });
cpSync(path.join(here, "workbench"), workspace, { recursive: true });
// RAYKIT_MEASURE_PREVIEW also times the preview on every rayshade example,
// copied into the workspace (with the test card as IMAGEFILE).
const shared = path.join(here, "..", "..", "..", "..", "shared");
const examples = path.join(shared, "scenes", "rayshade4-examples");
const measured = process.env.RAYKIT_MEASURE_PREVIEW
  ? readdirSync(examples).filter((n) => n.endsWith(".ray") && !n.endsWith(".def.ray")).sort()
  : [];
if (measured.length > 0) {
  cpSync(examples, path.join(workspace, "examples"), { recursive: true });
  cpSync(path.join(shared, "reference", "renders", "assets", "testcard.img"), path.join(workspace, "testcard.img"));
}
writeFileSync(
  path.join(userData, "User", "settings.json"),
  JSON.stringify({
    "raykit.defines": [`IMAGEFILE=${path.join(workspace, "testcard.img")}`],
    "workbench.startupEditor": "none",
    "security.workspace.trust.enabled": false,
    "telemetry.telemetryLevel": "off",
    "extensions.autoCheckUpdates": false,
  }),
);
execFileSync(codeServer, ["--extensions-dir", extensions, "--install-extension", process.env.VSIX ?? path.join(here, "..", "raykit.vsix")], {
  stdio: "inherit",
});

const server = spawn(
  codeServer,
  [
    "--auth", "none", "--bind-addr", `127.0.0.1:${port}`, "--disable-telemetry", "--disable-update-check",
    "--disable-workspace-trust", "--extensions-dir", extensions, "--user-data-dir", userData, workspace,
  ],
  { detached: true, stdio: "ignore" },
);

function check(what, ok) {
  if (!ok) {
    throw new Error(`FAILED: ${what}`);
  }
  console.log(`ok: ${what}`);
}

let browser;
let failure;
try {
  browser = await chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run"],
  });
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  for (let attempt = 0; ; attempt++) {
    try {
      await page.goto(`http://127.0.0.1:${port}/?folder=${encodeURIComponent(workspace)}`, { timeout: 10000 });
      break;
    } catch (error) {
      if (attempt > 30) throw error;
      await page.waitForTimeout(500);
    }
  }
  await page.waitForSelector(".monaco-workbench", { timeout: 60000 });
  check("the workbench loads", true);

  await page.locator(".explorer-folders-view .monaco-list-row", { hasText: "scene.ray" }).first().click();
  await page.waitForSelector(".editor-instance .monaco-editor .view-lines", { timeout: 30000 });
  check("the scene opens", true);

  await page.waitForSelector(".squiggly-error", { timeout: 60000 });
  check("the error squiggle appears", true);

  // Inlay hints arriving after the mouse came to rest can move the text
  // from under it, and the hover then never opens: rest on `fov` again
  // until it does.
  const fov = page.locator(".view-line span", { hasText: /^fov$/ }).first();
  const hover = page.locator(".monaco-hover-content", { hasText: "33.75" });
  const hoverDeadline = Date.now() + 60000;
  for (;;) {
    try {
      const box = await fov.boundingBox({ timeout: 5000 });
      await page.mouse.move(0, 0);
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await hover.first().waitFor({ state: "visible", timeout: 5000 });
      break;
    } catch (error) {
      // The line may be redrawn (and `fov` briefly gone) meanwhile.
      if (Date.now() > hoverDeadline) throw error;
    }
  }
  check("the hover on fov shows the derived vfov", true);

  await page.waitForSelector(".colorpicker-color-decoration", { timeout: 30000 });
  check("colour swatches are shown", (await page.locator(".colorpicker-color-decoration").count()) >= 1);

  await page.keyboard.press("Escape");
  await page.keyboard.press("F1");
  await page.keyboard.type("Raykit: Show Preview");
  await page.keyboard.press("Enter");
  await page.locator(".editor-instance .view-line").first().click();
  await page.keyboard.press("Control+End");
  await page.keyboard.press("ArrowUp");
  await page.keyboard.press("End");
  // The panel lists the short sphere's error until the scene is fixed.
  await page.keyboard.type(" 0");
  // Keystroke to full picture of the edited text, for BENCHMARKS.md: the
  // picture's `data-version` names the document version it shows.
  async function measurePreviewLatency(label = "scene.ray") {
    const version = async () => {
      for (const frame of page.frames()) {
        const found = await frame.$("img#preview").catch(() => null);
        if (found) {
          return {
            version: Number(await found.getAttribute("data-version")),
            pass: await found.getAttribute("data-pass"),
          };
        }
      }
      return { version: 0, pass: null };
    };
    const times = [];
    for (let edit = 0; edit < 12; edit++) {
      const before = (await version()).version;
      const start = Date.now();
      await page.keyboard.type(edit % 2 ? "1" : "0");
      await page.keyboard.press("Backspace");
      for (;;) {
        const now = await version();
        if (now.version > before + 1 && now.pass === "full") break;
        if (Date.now() - start > 10000) throw new Error("no new picture within 10 s");
        await page.waitForTimeout(5);
      }
      times.push(Date.now() - start);
      await page.waitForTimeout(300);
    }
    times.sort((a, b) => a - b);
    console.log(`preview latency of ${label} over ${times.length} edits: median ${times[times.length >> 1]} ms, max ${times[times.length - 1]} ms`);
  }

  // The preview's picture, once it is that of the document named `name`.
  async function pictureOf(name) {
    for (let attempt = 0; attempt < 120; attempt++) {
      for (const frame of page.frames()) {
        const found = await frame.$("img#preview").catch(() => null);
        const document = found && (await found.getAttribute("data-document").catch(() => null));
        if (document && decodeURIComponent(document).endsWith(name)) {
          return found;
        }
      }
      await page.waitForTimeout(500);
    }
    return null;
  }
  check("the preview panel shows an image", (await pictureOf("scene.ray")) !== null);
  if (process.env.RAYKIT_MEASURE_PREVIEW) {
    await measurePreviewLatency();
    for (const name of measured) {
      await page.keyboard.press("Control+P");
      await page.keyboard.type(`examples/${name}`);
      await page.waitForTimeout(500);
      await page.keyboard.press("Enter");
      await pictureOf(name);
      // Quick open leaves the focus in the scene's editor.
      await page.keyboard.press("Control+End");
      await measurePreviewLatency(name);
    }
  }
  // Another scene: the panel follows the active editor with that scene's
  // own picture, not the last one's.
  await page.locator(".explorer-folders-view .monaco-list-row", { hasText: "other.ray" }).first().click();
  check("the preview follows the active editor to its own picture", (await pictureOf("other.ray")) !== null);
  await page.waitForTimeout(500);
  await page.screenshot({ path: screenshot });
  console.log(`screenshot: ${screenshot}`);
  console.log("raykit workbench: all checks passed");
} catch (error) {
  failure = error;
  await browser?.contexts()[0]?.pages()[0]?.screenshot({ path: screenshot }).catch(() => undefined);
} finally {
  await browser?.close();
  try {
    process.kill(-server.pid, "SIGKILL");
  } catch {}
}
if (failure) {
  console.error(String(failure));
  process.exit(1);
}
