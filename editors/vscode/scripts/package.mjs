// Packages the extension: `npm run package` makes the generic .vsix, which
// runs the `raykit` on PATH (or `raykit.path`); `npm run package -- --target
// linux-x64` makes a platform package that carries the server as
// server/raykit: RAYKIT_BIN names the binary, else the workspace's release
// build (target/release/raykit). Extra arguments go to vsce.
import { execFileSync } from "node:child_process";
import { chmodSync, copyFileSync, existsSync, mkdirSync, rmSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const extension = path.join(path.dirname(fileURLToPath(import.meta.url)), "..");
const args = process.argv.slice(2);
const at = args.indexOf("--target");
const target = at >= 0 ? args[at + 1] : undefined;
const server = path.join(extension, "server");
rmSync(server, { recursive: true, force: true });
if (target) {
  const windows = target.startsWith("win32");
  const binary = process.env.RAYKIT_BIN ?? path.join(extension, "..", "..", "target", "release", windows ? "raykit.exe" : "raykit");
  if (!existsSync(binary)) {
    console.error(`package: no raykit binary at ${binary}: build it (cargo build --release) or set RAYKIT_BIN`);
    process.exit(1);
  }
  mkdirSync(server);
  const packed = path.join(server, windows ? "raykit.exe" : "raykit");
  copyFileSync(binary, packed);
  chmodSync(packed, 0o755);
}
const out = args.includes("-o") || args.includes("--out") ? [] : ["-o", target ? `raykit-${target}.vsix` : "raykit.vsix"];
const vsce = path.join(extension, "node_modules", ".bin", "vsce");
try {
  execFileSync(vsce, ["package", "--allow-missing-repository", ...out, ...args], { cwd: extension, stdio: "inherit" });
} finally {
  rmSync(server, { recursive: true, force: true });
}
