// Real ariso-server and ariso-gateway processes on loopback ports for the
// tests. The binaries: $ARISO_SERVER and $ARISO_CLIENT, else the release
// build's.
import { spawn, execFile } from "node:child_process";
import * as path from "node:path";
import { fileURLToPath } from "node:url";
import { promisify } from "node:util";

const here = path.dirname(fileURLToPath(import.meta.url));
export const root = path.resolve(here, "../../..");
export const SERVER = process.env.ARISO_SERVER ?? path.join(root, "build/release/server/ariso-server");
export const CLIENT = process.env.ARISO_CLIENT ?? path.join(root, "build/release/client/ariso-client");
export const GATEWAY = path.join(here, "../ariso-gateway");
export const SHARED = process.env.ARISO_SHARED_DIR ?? path.resolve(root, "../shared");

// Starts `command args` and waits (up to 60 s) for a stderr line matching
// `ready` (its first group is returned as `address`).
function start(command, args, ready) {
  return new Promise((resolve, reject) => {
    const child = spawn(command, args, { stdio: ["ignore", "ignore", "pipe"] });
    let log = "";
    const timer = setTimeout(() => reject(new Error(`${command} did not start in 60 s:\n${log}`)), 60000);
    child.stderr.on("data", (d) => {
      log += d;
      const m = log.match(ready);
      if (m && timer) {
        clearTimeout(timer);
        resolve({
          address: m[1],
          child,
          log: () => log,
          stop: () => new Promise((r) => {
            if (child.exitCode !== null) return r();
            child.once("exit", () => r());
            child.kill("SIGTERM");
          }),
        });
      }
    });
    child.once("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`${command} exited with ${code}:\n${log}`));
    });
  });
}

export function startServer(args = []) {
  return start(SERVER, ["--listen", "127.0.0.1:0", "--quiet", ...args], /listening on (127\.0\.0\.1:\d+)/);
}

export async function startGateway(upstream, args = []) {
  const g = await start(GATEWAY, ["--listen", "127.0.0.1:0", "--upstream", upstream, ...args],
                        /listening on http:\/\/(127\.0\.0\.1:\d+)\//);
  return { ...g, url: `http://${g.address}` };
}

export async function client(args) {
  return promisify(execFile)(CLIENT, args, { maxBuffer: 1 << 28 });
}
