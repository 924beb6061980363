// The viewer in Debian's Chromium (headless, software WebGL), driven by
// Playwright against a real ariso-server and gateway on loopback ports.
// Screenshots go to build/web-test/.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";

import { chromium } from "playwright-core";

import { client, root, startGateway, startServer } from "./processes.mjs";

const artefacts = path.join(root, "build/web-test");
fs.mkdirSync(artefacts, { recursive: true });
let server, gateway, browser;
before(async () => {
  server = await startServer();  // the built-in volumes
  gateway = await startGateway(server.address, ["--quiet"]);
  browser = await chromium.launch({
    executablePath: process.env.ARISO_CHROMIUM ?? "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync"],
  });
});
after(async () => {
  await browser?.close();
  await gateway?.stop();
  await server?.stop();
});

// A page of the viewer at `query`, once its first mesh is on screen.
async function open(query, { viewport = { width: 1100, height: 760 }, through = gateway } = {}) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.errors = errors;
  await page.goto(`${through.url}/?${query}`);
  await page.waitForFunction(() => window.arisoTimings?.length > 0, null, { timeout: 60000 });
  return page;
}

// Runs `action` and waits for the next mesh on screen.
async function nextMesh(page, action) {
  const n = await page.evaluate(() => window.arisoTimings.length);
  await action();
  await page.waitForFunction((n) => window.arisoTimings.length > n, n, { timeout: 60000 });
  return view(page);
}

async function view(page) {
  return page.evaluate(() => ({
    triangles: Number(document.querySelector("[data-testid=triangles]").textContent),
    cache: document.querySelector("[data-testid=cache]").textContent,
    flags: document.querySelector("[data-testid=cache]").dataset.flags,
    partition: document.querySelector("[data-testid=cache]").dataset.partition,
    status: document.querySelector("[data-testid=status]").textContent,
    error: document.querySelector("[data-testid=error]").hidden ? "" : document.querySelector("[data-testid=error]").textContent,
  }));
}

// The canvas pixels that are not the background: their share of the canvas,
// and their bounding box in canvas pixels (inclusive; null when none are).
async function drawnPixels(page) {
  return page.evaluate(() => {
    const src = document.querySelector("[data-testid=view]");
    const c = document.createElement("canvas");
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext("2d");
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let drawn = 0, left = Infinity, top = Infinity, right = -1, bottom = -1;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0x20) + Math.abs(d[i + 1] - 0x24) + Math.abs(d[i + 2] - 0x2b) > 24) {
        ++drawn;
        const x = (i / 4) % c.width, y = Math.floor(i / 4 / c.width);
        left = Math.min(left, x);
        right = Math.max(right, x);
        top = Math.min(top, y);
        bottom = Math.max(bottom, y);
      }
    }
    return { share: drawn / (d.length / 4), width: c.width, height: c.height,
             box: drawn > 0 ? { left, top, right, bottom } : null };
  });
}

async function drawnShare(page) {
  return (await drawnPixels(page)).share;
}

// Why the drawn mesh is not framed ("" when it is): it must lie strictly
// inside the canvas (no drawn pixel on its border rows and columns) and span
// at least 60 % of its width or of its height.
function framingFault({ width, height, box }) {
  if (!box) return "nothing drawn";
  const faults = [];
  if (box.left < 1) faults.push("touches the left edge");
  if (box.top < 1) faults.push("touches the top edge");
  if (box.right > width - 2) faults.push("touches the right edge");
  if (box.bottom > height - 2) faults.push("touches the bottom edge");
  const span = Math.max((box.right - box.left + 1) / width, (box.bottom - box.top + 1) / height);
  if (span < 0.6) faults.push(`spans only ${(100 * span).toFixed(0)} %`);
  return faults.length ? `${faults.join(", ")} (box ${JSON.stringify(box)} in ${width}x${height})` : "";
}

// Until the page has drawn at its new size.
async function frames(page) {
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

async function setValue(page, testid, value, event) {
  await page.evaluate(([testid, value, event]) => {
    const e = document.querySelector(`[data-testid=${testid}]`);
    e.value = String(value);
    e.dispatchEvent(new Event(event));
  }, [testid, value, event]);
}

async function serverStats() {
  return JSON.parse((await client(["--server", server.address, "stats"])).stdout);
}

test("a 3D volume: the mesh the page shows is the one ariso-client gets, and it is drawn", async () => {
  const page = await open("volume=genus2");
  const shown = await view(page);
  const cli = JSON.parse((await client(["--server", server.address, "extract", "genus2", "--stats", "-"])).stdout);
  assert.equal(shown.triangles, cli.triangles);
  assert.ok((await drawnShare(page)) > 0.03);
  await page.screenshot({ path: path.join(artefacts, "genus2.png") });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("a mesh in Draco parts is welded into the one ariso-client gets in one stream", async () => {
  const page = await open("volume=marschner-lobb");
  const shown = await view(page);
  const cli = JSON.parse((await client(["--server", server.address, "extract", "marschner-lobb", "--stats", "-"])).stdout);
  assert.equal(shown.triangles, cli.triangles);
  assert.match(await page.getByTestId("bytes").textContent(), /in [2-4] Draco parts/);
  assert.ok((await drawnShare(page)) > 0.03);
  await page.screenshot({ path: path.join(artefacts, "marschner-lobb-parts.png") });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test("a new isovalue in the band reuses its flags and partition", async () => {
  const page = await open("volume=marschner-lobb");
  await nextMesh(page, () => page.selectOption("[data-testid=band]", "0.2"));
  const url = new URL(page.url());
  const [lo, hi] = url.searchParams.get("band").split(",").map(Number);
  const moved = await nextMesh(page, () => setValue(page, "iso-text", (lo + 3 * hi) / 4, "change"));
  assert.equal(moved.flags, "hit", moved.cache);
  assert.equal(moved.partition, "hit", moved.cache);
  assert.match(moved.cache, /mesh miss/);
  assert.deepEqual(new URL(page.url()).searchParams.get("band"), url.searchParams.get("band"));
  await page.screenshot({ path: path.join(artefacts, "marschner-lobb-band.png") });
  // The band of a shared URL is the band asked for: its partition is reused.
  const again = await open(`volume=marschner-lobb&iso=${(3 * lo + hi) / 4}&band=${lo},${hi}`);
  const shared = await view(again);
  assert.equal(shared.partition, "hit", shared.cache);
  assert.equal(new URL(again.url()).searchParams.get("band"), url.searchParams.get("band"));
  await again.close();
  await page.close();
});

test("a dragged slider cancels the requests it supersedes, on the server", async () => {
  const page = await open("volume=marschner-lobb&iso=0.3");
  const before = (await serverStats()).cancelled_requests;
  await nextMesh(page, async () => {
    for (let i = 0; i < 10; ++i) {
      await setValue(page, "iso", 0.31 + 0.013 * i, "input");  // each one a cold partition
      await page.waitForTimeout(60);
    }
  });
  // Wait for the last mesh (the one for the last value).
  await page.waitForFunction(() => document.querySelector("[data-testid=iso-text]").value.startsWith("0.427"));
  await page.waitForFunction(() => document.querySelector("[data-testid=status]").textContent === "ready");
  let cancelled = 0;
  for (let i = 0; i < 100 && cancelled === 0; ++i) {
    cancelled = (await serverStats()).cancelled_requests - before;
    if (cancelled === 0) await page.waitForTimeout(50);
  }
  assert.ok(cancelled >= 1, `cancelled ${cancelled}`);
  console.log(`# ${cancelled} of 10 superseded requests cancelled on the server`);
  await page.close();
});

test("the ROI changes the mesh, and a shared URL gives the same view", async () => {
  const page = await open("volume=marschner-lobb&iso=0.5");
  const plain = await view(page);
  const withRoi = await nextMesh(page, () => page.check("[data-testid=roi]"));
  assert.notEqual(withRoi.triangles, plain.triangles);
  const roi = new URL(page.url()).searchParams.get("roi");
  assert.match(roi, /^\d+,\d+,\d+;\d+,\d+,\d+$/);
  // Drag the far corner's handle in the view: a new ROI and a new mesh.
  const [, [x, y]] = await page.evaluate(() => window.arisoRoiHandles());
  const dragged = await nextMesh(page, async () => {
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x - 40, y + 30, { steps: 8 });
    await page.mouse.up();
  });
  assert.notEqual(new URL(page.url()).searchParams.get("roi"), roi);
  assert.notEqual(dragged.triangles, withRoi.triangles);
  await page.screenshot({ path: path.join(artefacts, "marschner-lobb-roi.png") });
  // Reload elsewhere from the URL.
  const shared = page.url();
  const again = await open(new URL(shared).search.slice(1));
  const reloaded = await view(again);
  assert.equal(reloaded.triangles, dragged.triangles);
  assert.equal(again.url(), shared);
  assert.equal(await again.inputValue("[data-testid=iso-text]"), "0.5");
  assert.ok(await again.isChecked("[data-testid=roi]"));
  await again.screenshot({ path: path.join(artefacts, "marschner-lobb-roi-reloaded.png") });
  await again.close();
  await page.close();
});

test("a 4D volume: the time slider steps through slices", async () => {
  const page = await open("volume=genus2");
  const first = await nextMesh(page, () => page.selectOption("[data-testid=volume]", "moving-spheres"));
  assert.ok(first.triangles > 0);
  assert.ok(await page.isVisible("[data-testid=time]"));
  const later = await nextMesh(page, () => setValue(page, "time", 12, "input"));
  assert.ok(later.triangles > 0);
  assert.equal(new URL(page.url()).searchParams.get("time"), "12");
  assert.match(later.cache, /tetrahedra hit/);  // every slice from the one cached 4D surface
  await page.screenshot({ path: path.join(artefacts, "moving-spheres-t12.png") });
  const share = await drawnShare(page);
  assert.ok(share > 0.01, `drawn ${share}`);
  await page.close();
});

test("an interval volume: its morphing surface and its boundary", async () => {
  const page = await open("volume=genus2");
  const morph = await nextMesh(page, () => page.check("[data-testid=interval]"));
  assert.ok(morph.triangles > 0);
  const boundary = await nextMesh(page, () => page.check("[data-testid=boundary]"));
  assert.match(boundary.cache, /tetrahedra hit/);
  const url = new URL(page.url());
  assert.equal(url.searchParams.get("bound"), "1");
  const isovalues = url.searchParams.get("interval");
  const cli = JSON.parse((await client(["--server", server.address, "extract", "genus2", "--isovalues", isovalues,
                                        "--boundary", "--stats", "-"])).stdout);
  assert.equal(boundary.triangles, cli.triangles);
  assert.notEqual(boundary.triangles, morph.triangles);
  await page.screenshot({ path: path.join(artefacts, "genus2-interval-boundary.png") });
  await page.close();
});

// The framing volumes: gyroids, whose surface reaches every face of their
// grid (the mesh's box is the volume's), on a flat, a tall and a cubic grid,
// one on a cubic grid made flat by its spacing (a raw file: a catalog gives
// spacing to raw files only), and genus2, much smaller than its grid in z.
const WIDE = { width: 1100, height: 760 }, NARROW = { width: 640, height: 1000 };  // canvases 800x760, 340x1000
async function withFramingVolumes(f) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "ariso-framing-"));
  const n = [48, 48, 48];
  const values = new Float32Array(n[0] * n[1] * n[2]);
  const k = 2 * Math.PI, at = (i, a) => -1 + (2 * i) / (n[a] - 1);
  for (let z = 0, i = 0; z < n[2]; ++z) {
    for (let y = 0; y < n[1]; ++y) {
      for (let x = 0; x < n[0]; ++x, ++i) {
        const [px, py, pz] = [at(x, 0), at(y, 1), at(z, 2)];
        values[i] = Math.sin(k * px) * Math.cos(k * py) + Math.sin(k * py) * Math.cos(k * pz) + Math.sin(k * pz) * Math.cos(k * px);
      }
    }
  }
  fs.writeFileSync(path.join(dir, "gyroid-flat-spacing.raw"), new Uint8Array(values.buffer));
  // (A catalog's synth: volume is given its isovalue: it does not take the field's default.)
  const synth = { "flat": "synth:gyroid:128,128,16", "tall": "synth:gyroid:16,16,128", "cube": "synth:gyroid:48", "genus2": "synth:genus2" };
  fs.writeFileSync(path.join(dir, "catalog.toml"),
    Object.entries(synth).map(([id, spec]) => `[[volume]]\nid = "${id}"\npath = "${spec}"\nisovalue = 0.0\n`).join("\n") +
    `\n[[volume]]\nid = "flat-spacing"\npath = "gyroid-flat-spacing.raw"\nisovalue = 0.0\ndims = [${n}]\ntype = "float32"\n` +
    `spacing = [1.0, 1.0, 0.15]\n`);
  const framingServer = await startServer(["--catalog", path.join(dir, "catalog.toml")]);
  const framingGateway = await startGateway(framingServer.address, ["--quiet"]);
  try {
    await f(framingGateway, [...Object.keys(synth), "flat-spacing"]);
  } finally {
    await framingGateway.stop();
    await framingServer.stop();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

test("the view frames the mesh: flat, tall and cubic volumes on a wide and a narrow canvas", async () => {
  await withFramingVolumes(async (through, ids) => {
    const faults = [];
    for (const id of ids) {
      for (const viewport of [WIDE, NARROW]) {
        const page = await open(`volume=${id}`, { viewport, through });
        const fault = framingFault(await drawnPixels(page));
        if (fault) faults.push(`${id} at ${viewport.width}x${viewport.height}: ${fault}`);
        await page.screenshot({ path: path.join(artefacts, `framing-${id}-${viewport.width}x${viewport.height}.png`) });
        assert.deepEqual(page.errors, []);
        await page.close();
      }
    }
    assert.deepEqual(faults, []);
  });
});

test("a resize frames the mesh again until the user moves the camera, then keeps the user's view", async () => {
  await withFramingVolumes(async (through) => {
    const page = await open("volume=flat", { viewport: WIDE, through });
    await page.setViewportSize(NARROW);
    await frames(page);
    assert.equal(framingFault(await drawnPixels(page)), "", "narrowed");
    assert.equal(new URL(page.url()).searchParams.get("cam"), null);  // the fitted camera is no choice of the user's
    // Turn the view with the mouse: the camera goes into the URL, and a
    // resize there and back leaves it where the user put it.
    const canvas = await page.getByTestId("view").boundingBox();
    await page.mouse.move(canvas.x + canvas.width / 2, canvas.y + canvas.height / 2);
    await page.mouse.down();
    await page.mouse.move(canvas.x + canvas.width / 2 + 60, canvas.y + canvas.height / 2 + 20, { steps: 6 });
    await page.mouse.up();
    await page.waitForFunction(() => new URLSearchParams(location.search).has("cam"));
    const cam = new URL(page.url()).searchParams.get("cam");
    const turned = await drawnPixels(page);
    await page.setViewportSize(WIDE);
    await frames(page);
    await page.setViewportSize(NARROW);
    await frames(page);
    assert.deepEqual((await drawnPixels(page)).box, turned.box);
    assert.equal(new URL(page.url()).searchParams.get("cam"), cam);
    assert.deepEqual(page.errors, []);
    await page.close();
  });
});

test("the upstream stopped: the page says so", async () => {
  const page = await open("volume=genus2");
  await server.stop();
  await setValue(page, "iso-text", 0.05, "change");
  await page.waitForFunction(() => !document.querySelector("[data-testid=error]").hidden, null, { timeout: 30000 });
  const shown = await view(page);
  assert.match(shown.error, /^Unavailable: /);
  await page.screenshot({ path: path.join(artefacts, "upstream-down.png") });
  await page.close();
});
