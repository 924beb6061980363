// The gateway in front of deploy/cluster.sh (3 replicas behind nginx), the
// replica serving a call killed at each point of it (ariso-server
// --test-pause): before the header, between chunks, after the last chunk,
// during a Prepare. No call is lost, and the browser gets the mesh an
// undisturbed call gets, never a broken attempt's part of it.
// $ARISO_KILL_TRIALS kills per point (default 5, for CI's time;
// tests/server/cluster_test.cc kills 50 times per point through the C++
// client, and this test passes at 50 too).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFile } from "node:child_process";
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";
import { promisify } from "node:util";

import { createClient } from "@connectrpc/connect";
import { createConnectTransport } from "@connectrpc/connect-node";

import { IsosurfaceService } from "../dist/isosurface_pb.js";
import { SERVER, SHARED, root, startGateway } from "./processes.mjs";

const run = promisify(execFile);
const CLUSTER = path.join(root, "deploy/cluster.sh");
const TRIALS = Number(process.env.ARISO_KILL_TRIALS ?? 5);
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "ariso-kill-test-"));
const catalog = path.join(tmp, "catalog.toml");
fs.writeFileSync(catalog,
  `[[volume]]\nid = "head"\npath = "${path.join(SHARED, "data/ct_head_cranium0051.nrrd")}"\nisovalue = 300.5\n\n` +
  `[[volume]]\nid = "neghip"\npath = "${path.join(SHARED, "data/neghip.nrrd")}"\nisovalue = 60\n`);
after(() => fs.rmSync(tmp, { recursive: true, force: true }));

const cluster = (...args) => run(CLUSTER, args, { env: { ...process.env, ARISO_SERVER: SERVER } });

async function collect(stream) {
  const chunks = [];
  let header;
  for await (const m of stream) {
    if (m.part.case === "header") header = m.part.value;
    else if (m.part.case === "chunk") chunks.push(m.part.value);
  }
  return { header, bytes: Buffer.concat(chunks), chunks: chunks.length };
}

const pauses = (dir, k, point) => {
  const log = path.join(dir, `replica-${k + 1}.log`);
  const text = fs.existsSync(log) ? fs.readFileSync(log, "utf8") : "";
  return text.split("\n").filter((l) => l === `ariso-server: test pause at ${point}`).length;
};

// Full resolution in four Draco parts: four chunks, so that a kill can land between two.
const extract = { volumeId: "head", isovalue: 300.5, full: true, dracoParts: 4, progress: true };

for (const point of ["header", "chunk", "end", "prepare"]) {
  test(`a replica killed at ${point}, ${TRIALS} times: no call lost, the same mesh`, async () => {
    const dir = path.join(tmp, point);
    const up = await cluster("up", "--replicas", "3", "--dir", dir, "--catalog", catalog, "--fail-timeout", "1",
                             "--", "--quiet", "--test-pause", `${point}:150`);
    const replicas = [...up.stdout.matchAll(/^replica (\S+) (\d+)$/gm)].map((m) => Number(m[2]));
    const balancer = up.stdout.match(/^balancer (\S+)$/m)[1];
    const gateway = await startGateway(balancer, ["--quiet"]);
    const restarting = replicas.map(() => null);
    try {
      const browser = createClient(IsosurfaceService,
        createConnectTransport({ baseUrl: gateway.url, httpVersion: "1.1", useBinaryFormat: true }));
      const want = await collect(browser.extract(extract));
      assert.ok(want.chunks >= 4, `${want.chunks} chunks`);
      for (let trial = 0; trial < TRIALS; ++trial) {
        const before = replicas.map((_, k) => pauses(dir, k, point));
        const call = point === "prepare" ? browser.prepare({ volumeId: "neghip", isovalue: 60 })
                                         : collect(browser.extract(extract));
        let k = -1;
        for (let wait = 0; k < 0 && wait < 6000; ++wait) {
          k = replicas.findIndex((_, i) => pauses(dir, i, point) > before[i]);
          if (k < 0) await new Promise((r) => setTimeout(r, 5));
        }
        assert.ok(k >= 0, `trial ${trial}: no replica paused at ${point}`);
        if (restarting[k]) replicas[k] = await restarting[k];
        process.kill(replicas[k], "SIGKILL");
        const got = await call;
        if (point !== "prepare") assert.ok(Buffer.compare(got.bytes, want.bytes) === 0, `trial ${trial}: another mesh`);
        // Up again on its port while the next trials run.
        const pid = replicas[k];
        restarting[k] = (async () => {
          for (let i = 0; i < 1000; ++i) {
            try { process.kill(pid, 0); } catch { break; }
            await new Promise((r) => setTimeout(r, 5));
          }
          const out = await cluster("restart", "--dir", dir, "--replica", String(k + 1));
          return Number(out.stdout.match(/^replica \S+ (\d+)$/m)[1]);
        })();
      }
    } finally {
      await Promise.allSettled(restarting.filter(Boolean));
      await gateway.stop();
      await cluster("down", "--dir", dir);
    }
  });
}
