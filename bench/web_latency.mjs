// The viewer's latency in a browser, through the gateway: from the
// isovalue's input event to the mesh on screen, split into request (until
// the header; of it, `server` is the server's own stage times), transfer
// (the chunks), Draco decode and upload + draw, for
// a cold query (a new isovalue, no band), a new isovalue in a prepared band
// and an identical query; p50 / p95 over REPS of each. Then the gateway's
// share: the same calls from Node, straight to ariso-server over gRPC and
// through the gateway over Connect, side by side.
//
//   node bench/web_latency.mjs      # after ./dev build and the web build (or: ./dev bench web)
// Environment: ARISO_SHARED_DIR (default ../shared), VOLUME (default
// ct_head_cranium0051.nrrd: about 290,000 triangles in the band), ISO (default 300),
// BAND (default 200:400), REPS (default 15).
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
const web = path.join(root, "client/web");
const load = (p) => import(pathToFileURL(path.join(web, p)).href);
const { chromium } = await load("node_modules/playwright-core/index.mjs");
const { createClient } = await load("node_modules/@connectrpc/connect/dist/esm/index.js");
const { createConnectTransport, createGrpcTransport } = await load("node_modules/@connectrpc/connect-node/dist/esm/index.js");
const { IsosurfaceService } = await load("dist/isosurface_pb.js");
const { startServer, startGateway } = await load("test/processes.mjs");

const shared = process.env.ARISO_SHARED_DIR ?? path.resolve(root, "../shared");
const file = process.env.VOLUME ?? "ct_head_cranium0051.nrrd";
const iso = Number(process.env.ISO ?? 300);
const [bandLo, bandHi] = (process.env.BAND ?? "200:400").split(":").map(Number);
const reps = Number(process.env.REPS ?? 15);

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "ariso-web-bench-"));
fs.writeFileSync(path.join(tmp, "catalog.toml"),
                 `[[volume]]\nid = "v"\npath = "${path.join(shared, "data", file)}"\nisovalue = ${iso}\n`);
const server = await startServer(["--catalog", path.join(tmp, "catalog.toml"), "--cache-mb", "4096"]);
const gateway = await startGateway(server.address, ["--quiet"]);
const browser = await chromium.launch({
  executablePath: process.env.ARISO_CHROMIUM ?? "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"],
});

const quantile = (xs, q) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};
const row = (name, ts, triangles) => {
  const parts = ["total", "request", "server", "transfer", "decode", "upload"];
  console.log(`${name.padEnd(48)} ${String(triangles).padStart(8)} tris  ` +
    parts.map((p) => `${p} ${quantile(ts.map((t) => t[p]), 0.5).toFixed(0)}/${quantile(ts.map((t) => t[p]), 0.95).toFixed(0)}`).join("  ") +
    "  ms p50/p95");
};

try {
  const open = async (query) => {
    const page = await browser.newPage({ viewport: { width: 1100, height: 760 } });
    await page.goto(`${gateway.url}/?${query}`);
    await page.waitForFunction(() => window.arisoTimings?.length > 0, null, { timeout: 300000 });
    return page;
  };
  const mesh = async (page, query) => {
    const n = await page.evaluate(() => window.arisoTimings?.length ?? 0);
    await page.evaluate((q) => {
      const e = document.querySelector("[data-testid=iso-text]");
      e.value = String(q);
      e.dispatchEvent(new Event("change"));
    }, query);
    await page.waitForFunction((n) => window.arisoTimings.length > n, n, { timeout: 300000 });
    return page.evaluate(() => ({ t: window.arisoTimings.at(-1), triangles: Number(document.querySelector("[data-testid=triangles]").textContent) }));
  };
  const page = await open(`volume=v&iso=${iso}`);
  console.log(`${file} at ${iso}, band [${bandLo}, ${bandHi}], ${reps} each, Chromium (software WebGL) through the gateway`);
  const step = (bandHi - bandLo) / (4 * reps + 4);
  // Cold: a new isovalue each time, no band (flags, partition and mesh computed).
  const cold = [];
  let triangles = 0;
  for (let i = 1; i <= Math.min(reps, 5); ++i) ({ t: cold[cold.length], triangles } = await mesh(page, iso + i * 0.37));
  row("cold (no band)", cold, triangles);
  // A prepared band: new isovalues inside it reuse flags and partition. The
  // viewer as it is (4 Draco parts at the server's default speed 8), at
  // speed 5 (the default until 2026-12-18), and in one stream, turn about,
  // the same isovalues.
  await page.close();
  const variants = [["4 parts", ""], ["4 parts, Draco speed 5", "&speed=5"], ["1 part", "&parts=1"]];
  const pages = [];
  for (const [, extra] of variants) pages.push(await open(`volume=v&iso=${iso}&band=${bandLo},${bandHi}${extra}`));
  const band = variants.map(() => []), same = variants.map(() => []);
  for (let i = 1; i <= reps; ++i) {
    for (let k = 0; k < variants.length; ++k) {
      ({ t: band[k][i - 1], triangles } = await mesh(pages[k], iso + (i % 2 ? 1 : -1) * i * step));
    }
  }
  variants.forEach(([name], k) => row(`new isovalue in the band, ${name}`, band[k], triangles));
  for (let i = 1; i <= reps; ++i) {
    for (let k = 0; k < variants.length; ++k) ({ t: same[k][i - 1], triangles } = await mesh(pages[k], iso + ((i % 2) ? 0 : 1e-9)));
  }
  variants.forEach(([name], k) => row(`identical query, ${name}`, same[k].slice(2), triangles));

  // The gateway's share, from Node: identical queries (the mesh cache), and
  // new isovalues in the band.
  const direct = createClient(IsosurfaceService, createGrpcTransport({ baseUrl: `http://${server.address}` }));
  const via = createClient(IsosurfaceService, createConnectTransport({ baseUrl: gateway.url, httpVersion: "1.1", useBinaryFormat: true }));
  const time = async (c, request) => {
    const t0 = performance.now();
    for await (const _ of c.extract(request)) { /* drain */ }
    return performance.now() - t0;
  };
  for (const [name, requestOf] of [
    ["identical query", () => ({ volumeId: "v", isovalue: iso, band: { lo: bandLo, hi: bandHi }, dracoParts: 4 })],
    ["new isovalue in the band", (i) => ({ volumeId: "v", isovalue: bandLo + (i + 0.5) * step, band: { lo: bandLo, hi: bandHi }, dracoParts: 4 })],
  ]) {
    const d = [], g = [];
    for (let i = 0; i < 2 * reps; ++i) {
      d.push(await time(direct, requestOf(2 * i)));
      g.push(await time(via, requestOf(2 * i + 1)));
    }
    const dp = quantile(d, 0.5), gp = quantile(g, 0.5);
    console.log(`gateway, ${name.padEnd(24)} direct gRPC ${dp.toFixed(1)} ms, through the gateway ${gp.toFixed(1)} ms p50: ` +
                `+${(100 * (gp / dp - 1)).toFixed(0)} %`);
  }
} finally {
  await browser.close();
  await gateway.stop();
  await server.stop();
}
