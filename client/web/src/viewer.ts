// The ariso viewer: volumes from the gateway, isosurfaces streamed with
// progress, decoded by three's Draco decoder and drawn with three.js. The
// view's state lives in the URL (view_state.ts).
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { DragControls } from "three/examples/jsm/controls/DragControls.js";
import { DRACOLoader } from "three/examples/jsm/loaders/DRACOLoader.js";
import { create } from "@bufbuild/protobuf";
import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport } from "@connectrpc/connect-web";

import {
  CacheResult,
  ExtractRequestSchema,
  IsosurfaceService,
  type ExtractHeader,
  type VolumeInfo,
} from "../gen/ariso/v1/isosurface_pb.js";
import { vertexNormals } from "./normals.js";
import { weldParts } from "./weld.js";
import { extractRequestOf, formatState, isovalueOf, parseState, round, type ViewState } from "./view_state.js";

const client = createClient(
  IsosurfaceService,
  createConnectTransport({ baseUrl: location.origin, useBinaryFormat: true }),
);
const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

// ---- the scene ----
const canvas = $<HTMLCanvasElement>("view");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20242b);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e7);
const controls = new OrbitControls(camera, canvas);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
camera.add(sun);
sun.position.set(1, 1, 2);
scene.add(camera);
const material = new THREE.MeshStandardMaterial({ color: 0xd9c7a7, roughness: 0.6, metalness: 0.05, side: THREE.DoubleSide });
let mesh: THREE.Mesh | undefined;
const roiBox = new THREE.Box3Helper(new THREE.Box3(), 0x53b3ff);
roiBox.visible = false;
scene.add(roiBox);
const handleGeometry = new THREE.SphereGeometry(1, 16, 12);
// Drawn over the surface, so that they can always be grabbed.
(roiBox.material as THREE.Material).depthTest = false;
roiBox.renderOrder = 1;
const handles = [0, 1].map(
  () => new THREE.Mesh(handleGeometry, new THREE.MeshBasicMaterial({ color: 0x53b3ff, depthTest: false })),
);
for (const h of handles) {
  h.visible = false;
  h.renderOrder = 2;
  scene.add(h);
}
const drag = new DragControls(handles, camera, canvas);
drag.addEventListener("dragstart", () => (controls.enabled = false));
drag.addEventListener("drag", () => updateRoiFromHandles(false));
drag.addEventListener("dragend", () => {
  controls.enabled = true;
  updateRoiFromHandles(true);
});

function resize() {
  const { clientWidth: w, clientHeight: h } = canvas;
  if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
}
let cameraSaveTimer = 0;
controls.addEventListener("change", () => {
  render();
  clearTimeout(cameraSaveTimer);
  cameraSaveTimer = window.setTimeout(() => {
    state.camera = [...camera.position.toArray(), ...controls.target.toArray()];
    saveState();
  }, 300);
});
function render() {
  resize();
  renderer.render(scene, camera);
}
window.addEventListener("resize", render);

const draco = new DRACOLoader();
draco.setDecoderPath("draco/");
function decodeDraco(bytes: Uint8Array): Promise<THREE.BufferGeometry> {
  return new Promise((resolve, reject) =>
    draco.parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer,
                (g) => resolve(g), (e) => reject(e)));
}

// The Draco parts of an answer, each decoded (in DRACOLoader's workers) as
// soon as its bytes are in, while the later parts still arrive; then welded
// into one geometry.
class PartDecoder {
  private readonly bytes: Uint8Array;
  private readonly ends: number[];
  private readonly parts: Promise<THREE.BufferGeometry>[] = [];
  private have = 0;
  constructor(total: number, sizes: number[]) {
    this.bytes = new Uint8Array(total);
    let at = 0;
    this.ends = sizes.length > 0 ? sizes.map((n) => (at += n)) : [total];
  }
  add(chunk: Uint8Array) {
    if (this.have + chunk.length > this.bytes.length) throw new Error("more bytes than the header announced");
    this.bytes.set(chunk, this.have);
    this.have += chunk.length;
    while (this.parts.length < this.ends.length && this.ends[this.parts.length] <= this.have) {
      const k = this.parts.length;
      const part = decodeDraco(this.bytes.subarray(k === 0 ? 0 : this.ends[k - 1], this.ends[k]));
      part.catch(() => {});  // awaited in geometry(); an early failure is not unhandled
      this.parts.push(part);
    }
  }
  get received() { return this.have; }
  async geometry(): Promise<THREE.BufferGeometry> {
    if (this.have !== this.bytes.length) {
      throw new Error(`${this.have} of the ${this.bytes.length} bytes the header announced came`);
    }
    if (this.parts.length === 1) return this.parts[0];
    const parts = await Promise.all(this.parts);
    const mesh = weldParts(parts.map((g) => ({
      position: g.getAttribute("position").array as Float32Array,
      normal: g.getAttribute("normal")?.array as Float32Array | undefined,
      index: g.index!.array,
    })));
    for (const g of parts) g.dispose();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(mesh.position, 3));
    if (mesh.normal) geometry.setAttribute("normal", new THREE.BufferAttribute(mesh.normal, 3));
    geometry.setIndex(new THREE.BufferAttribute(mesh.index, 1));
    return geometry;
  }
}

// ---- state, volumes ----
let state: ViewState = parseState(location.search);
let volumes: VolumeInfo[] = [];
let volume: VolumeInfo | undefined;
function saveState() {
  history.replaceState(null, "", `?${formatState(state)}`);
}

function showError(message: string) {
  const e = $("error");
  e.textContent = message;
  e.hidden = message === "";
}

function errorText(e: unknown): string {
  const c = ConnectError.from(e);
  return `${Code[c.code] ?? c.code}: ${c.rawMessage}`;
}

const iso = $<HTMLInputElement>("iso"), isoText = $<HTMLInputElement>("iso-text");
const time = $<HTMLInputElement>("time");

// The world position of vertex index p (x, y, z).
function toWorld(v: VolumeInfo, p: number[]) {
  return new THREE.Vector3(...[0, 1, 2].map((a) => (v.origin[a] ?? 0) + (v.spacing[a] ?? 1) * p[a]));
}

function worldBounds(v: VolumeInfo) {
  return new THREE.Box3(toWorld(v, [0, 0, 0]), toWorld(v, v.dims.map((n) => Number(n) - 1)));
}

function drawHistogram(v: VolumeInfo) {
  const c = $<HTMLCanvasElement>("histogram");
  const g = c.getContext("2d")!;
  c.width = c.clientWidth;
  g.clearRect(0, 0, c.width, c.height);
  const bins = v.histogram.map(Number);
  if (bins.length === 0) return;
  const top = Math.log1p(Math.max(...bins));
  g.fillStyle = "#7c8a9e";
  for (let i = 0; i < bins.length; ++i) {
    const h = (Math.log1p(bins[i]) / top) * c.height;
    const x0 = (i / bins.length) * c.width, x1 = ((i + 1) / bins.length) * c.width;
    g.fillRect(x0, c.height - h, Math.max(1, x1 - x0 - 0.5), h);
  }
  const x = ((isovalueOf(state, v) - v.minValue) / (v.maxValue - v.minValue || 1)) * c.width;
  g.fillStyle = "#ffb347";
  g.fillRect(x - 1, 0, 2, c.height);
  if (state.band) {
    const a = ((state.band[0] - v.minValue) / (v.maxValue - v.minValue || 1)) * c.width;
    const b = ((state.band[1] - v.minValue) / (v.maxValue - v.minValue || 1)) * c.width;
    g.fillStyle = "rgba(255,179,71,0.25)";
    g.fillRect(a, 0, Math.max(1, b - a), c.height);
  }
}

// The band menu shows the state's band width (a width from a shared URL
// that the menu lacks is added to it).
function syncBandMenu(v: VolumeInfo) {
  const menu = $<HTMLSelectElement>("band");
  if (!state.band) {
    menu.value = "0";
    return;
  }
  const fraction = (state.band[1] - state.band[0]) / (v.maxValue - v.minValue || 1);
  let option = [...menu.options].find((o) => Math.abs(Number(o.value) - fraction) <= 1e-4 * fraction);
  if (!option) {
    option = new Option(`${Number((100 * fraction).toPrecision(3))} % (from the URL)`, String(fraction));
    menu.add(option);
  }
  menu.value = option.value;
}

// The band follows the isovalue: kept while the isovalue stays inside (so
// its flags and partition are reused), centred on it again when it leaves.
function placeBand() {
  const width = Number($<HTMLSelectElement>("band").value);
  if (!volume || !(width > 0) || state.full || state.interval) {
    state.band = undefined;
    return;
  }
  const v = isovalueOf(state, volume), w = width * (volume.maxValue - volume.minValue);
  if (!state.band || v < state.band[0] || v > state.band[1] || Math.abs(state.band[1] - state.band[0] - w) > 1e-4 * w) {
    state.band = [round(v - w / 2), round(v + w / 2)];
  }
}

function syncControls() {
  const v = volume!;
  const value = isovalueOf(state, v);
  iso.min = String(v.minValue);
  iso.max = String(v.maxValue);
  iso.step = String((v.maxValue - v.minValue) / 1000 || 1);
  iso.value = String(value);
  isoText.value = String(round(value));
  syncBandMenu(v);
  $<HTMLInputElement>("full").checked = state.full;
  $<HTMLSelectElement>("max-box").value = String(state.maxBox);
  $<HTMLInputElement>("min-component").value = String(state.minComponent);
  $<HTMLInputElement>("wireframe").checked = state.wireframe;
  $<HTMLInputElement>("flat").checked = state.flat;
  $<HTMLInputElement>("normals").checked = state.normals;
  $<HTMLInputElement>("roi").checked = state.roi !== undefined;
  $<HTMLInputElement>("interval").checked = state.interval !== undefined;
  $("time-row").hidden = v.dimension !== 4;
  if (v.dimension === 4) {
    const t0 = v.origin[3] ?? 0, t1 = t0 + (v.spacing[3] ?? 1) * (Number(v.dims[3]) - 1);
    time.min = String(t0);
    time.max = String(t1);
    time.step = String((v.spacing[3] ?? 1) / 4);  // quarter frames
    time.value = String(state.time ?? t0);
    $("time-text").textContent = Number(time.value).toFixed(2);
  }
  $("interval-row").hidden = state.interval === undefined;
  if (state.interval) {
    $<HTMLInputElement>("interval-lo").value = String(round(state.interval[0]));
    $<HTMLInputElement>("interval-hi").value = String(round(state.interval[1]));
    $<HTMLInputElement>("morph").value = String(state.morph);
    $<HTMLInputElement>("boundary").checked = state.boundary;
    $<HTMLInputElement>("morph").disabled = state.boundary;
  }
  material.wireframe = state.wireframe;
  material.flatShading = state.flat;
  material.needsUpdate = true;
  drawHistogram(v);
  placeRoiBox();
}

// ---- the ROI: a box with two corner handles to drag, in vertex indices ----
function placeRoiBox() {
  const v = volume!;
  const on = state.roi !== undefined && !state.full;
  roiBox.visible = on;
  for (const h of handles) h.visible = on;
  if (!on) return;
  roiBox.box.set(toWorld(v, state.roi![0]), toWorld(v, state.roi![1]));
  handles[0].position.copy(roiBox.box.min);
  handles[1].position.copy(roiBox.box.max);
  const size = worldBounds(v).getSize(new THREE.Vector3()).length();
  for (const h of handles) h.scale.setScalar(size / 80);
  $("roi-text").textContent = `[${state.roi![0].join(", ")}] – [${state.roi![1].join(", ")}]`;
}

// The handles' positions on the page in CSS pixels, for tests that drag them.
(window as unknown as { arisoRoiHandles: () => number[][] }).arisoRoiHandles = () => {
  const r = canvas.getBoundingClientRect();
  return handles.map((h) => {
    const p = h.position.clone().project(camera);
    return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
  });
};

function updateRoiFromHandles(request: boolean) {
  const v = volume!;
  const index = (p: THREE.Vector3, a: number) =>
    Math.min(Number(v.dims[a]) - 1, Math.max(0, Math.round((p.getComponent(a) - (v.origin[a] ?? 0)) / (v.spacing[a] ?? 1))));
  const lo: number[] = [], hi: number[] = [];
  for (let a = 0; a < 3; ++a) {
    const i = index(handles[0].position, a), j = index(handles[1].position, a);
    // At least one cell wide, inside the grid.
    const l = Math.min(i, j, Number(v.dims[a]) - 2), h = Math.max(i, j, l + 1);
    lo.push(Math.max(0, l));
    hi.push(h);
  }
  if (v.dimension === 4) {
    lo.push(0);
    hi.push(Number(v.dims[3]) - 1);
  }
  state.roi = [lo, hi];
  placeRoiBox();
  render();
  if (request) changed();
}

// Smooth shading's normals, when the server sent none.
function addNormals(geometry: THREE.BufferGeometry) {
  if (geometry.getAttribute("normal") || !geometry.index) return;
  const position = geometry.getAttribute("position").array as Float32Array;
  geometry.setAttribute("normal", new THREE.BufferAttribute(vertexNormals(position, geometry.index.array), 3));
}

// ---- requests ----
let inflight: AbortController | undefined;
let requestNumber = 0;

// Milliseconds from the input event: until the header (of which `server`:
// the server's own stage times), then the chunks, the decode, upload + draw.
interface Timing { request: number; server: number; transfer: number; decode: number; upload: number; total: number }
(window as unknown as { arisoTimings: Timing[] }).arisoTimings = [];

async function extract(inputTime: number) {
  const v = volume!;
  inflight?.abort();  // a superseded request is cancelled; the server stops its work
  const abort = new AbortController();
  inflight = abort;
  const number = ++requestNumber;
  const request = create(ExtractRequestSchema, extractRequestOf(state, v) as never);
  const bar = $<HTMLProgressElement>("progress");
  bar.hidden = false;
  bar.removeAttribute("value");
  $("stage").textContent = "waiting";
  let header: ExtractHeader | undefined;
  let parts: PartDecoder | undefined;
  let firstByte = 0;
  try {
    for await (const m of client.extract(request, { signal: abort.signal })) {
      if (m.part.case === "progress") {
        bar.value = m.part.value.fraction;
        $("stage").textContent = m.part.value.stage;
      } else if (m.part.case === "header") {
        header = m.part.value;
        parts = new PartDecoder(Number(header.bytes), header.partBytes.map(Number));
        firstByte = performance.now();
      } else if (m.part.case === "chunk") {
        if (!parts) throw new Error("the server sent mesh bytes before the header");
        parts.add(m.part.value);
      }
    }
  } catch (e) {
    if (abort.signal.aborted) return;  // superseded: a newer request runs
    bar.hidden = true;
    $("stage").textContent = "";
    showError(errorText(e));
    $("status").textContent = "error";
    return;
  }
  if (number !== requestNumber || !header || !parts) return;
  const received = performance.now();
  const bytes = parts.received;
  let geometry = new THREE.BufferGeometry();
  try {
    if (bytes > 0) geometry = await parts.geometry();
  } catch (e) {
    showError(`the mesh did not decode: ${e}`);
    return;
  }
  if (number !== requestNumber) return;
  const decoded = performance.now();
  if (!state.flat && bytes > 0) addNormals(geometry);
  const first = mesh === undefined;
  if (mesh) {
    mesh.geometry.dispose();
    mesh.geometry = geometry;
  } else {
    mesh = new THREE.Mesh(geometry, material);
    scene.add(mesh);
  }
  if (first && !state.camera) aim(v);
  render();
  const drawn = performance.now();
  bar.hidden = true;
  $("stage").textContent = "";
  showError("");
  const triangles = geometry.index ? geometry.index.count / 3 : 0;
  const timing: Timing = {
    request: firstByte - inputTime,
    server: 1e3 * header.seconds.reduce((sum, s) => sum + s.seconds, 0),
    transfer: received - firstByte,
    decode: decoded - received,
    upload: drawn - decoded,
    total: drawn - inputTime,
  };
  (window as unknown as { arisoTimings: Timing[] }).arisoTimings.push(timing);
  showHeader(header, triangles, bytes, timing);
}

// Points the camera from `position` at `target` (the volume's centre and a
// view from the front-right above, by default), z up, its clipping planes
// fitted to the volume.
function aim(v: VolumeInfo, position?: number[], target?: number[]) {
  const box = worldBounds(v);
  const center = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3()).length();
  controls.target.copy(target ? new THREE.Vector3().fromArray(target) : center);
  camera.position.copy(
    position ? new THREE.Vector3().fromArray(position) : center.add(new THREE.Vector3(0.45, -0.7, 0.5).multiplyScalar(size)),
  );
  camera.up.set(0, 0, 1);
  camera.near = size / 1000;
  camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();
}

const CACHE_NAMES: Record<number, string> = {
  [CacheResult.NOT_USED]: "unused",
  [CacheResult.HIT]: "hit",
  [CacheResult.MISS]: "miss",
};
function showHeader(h: ExtractHeader, triangles: number, bytes: number, t: Timing) {
  $("triangles").textContent = String(triangles);
  $("vertices").textContent = String(h.vertices);
  const parts = h.partBytes.length;
  $("bytes").textContent = `${(bytes / 1024).toFixed(1)} KiB` + (parts > 1 ? ` in ${parts} Draco parts` : "");
  $("mode").textContent = h.mode + (h.time !== undefined ? `, t = ${h.time.toFixed(2)}` : "");
  $("latency").textContent = `${t.total.toFixed(0)} ms (request ${t.request.toFixed(0)}, transfer ${t.transfer.toFixed(0)}, ` +
    `decode ${t.decode.toFixed(0)}, draw ${t.upload.toFixed(0)})`;
  const c = h.cache;
  $("cache").textContent = c
    ? `flags ${CACHE_NAMES[c.flags]}, partition ${CACHE_NAMES[c.partition]}, mesh ${CACHE_NAMES[c.mesh]}` +
      (c.tetrahedra === CacheResult.HIT || c.tetrahedra === CacheResult.MISS ? `, tetrahedra ${CACHE_NAMES[c.tetrahedra]}` : "")
    : "";
  $("cache").dataset.flags = c ? CACHE_NAMES[c.flags] : "";
  $("cache").dataset.partition = c ? CACHE_NAMES[c.partition] : "";
  $("stages").textContent = h.seconds.map((s) => `${s.stage} ${(s.seconds * 1e3).toFixed(1)} ms`).join(", ");
  $("status").textContent = "ready";
}

// Coalesces bursts of input (a dragged slider) into one request per frame:
// an input after a quiet frame asks at once, the later ones of a burst at
// the next frame (waiting for a frame cost up to 17 ms a query).
const FRAME_MS = 1000 / 60;
let pending = 0;
let lastAsked = -Infinity;
function changed() {
  placeBand();
  saveState();
  syncControls();
  const inputTime = performance.now();
  cancelAnimationFrame(pending);
  $("status").textContent = "loading";
  const ask = () => {
    lastAsked = performance.now();
    void extract(inputTime);
  };
  if (inputTime - lastAsked >= FRAME_MS) {
    ask();
  } else {
    pending = requestAnimationFrame(ask);
  }
}

async function selectVolume(id: string, fresh: boolean) {
  volume = volumes.find((v) => v.id === id) ?? volumes[0];
  if (!volume) return;
  if (fresh) state = { ...parseState(""), volume: volume.id, wireframe: state.wireframe, flat: state.flat };
  state.volume = volume.id;
  $<HTMLSelectElement>("volume").value = volume.id;
  $("volume-info").textContent =
    `${volume.dimension}D ${volume.dims.join("×")} ${volume.scalarType}, values ${volume.minValue.toPrecision(4)} .. ` +
    `${volume.maxValue.toPrecision(4)}${volume.description ? ` — ${volume.description}` : ""}`;
  if (mesh) {
    scene.remove(mesh);
    mesh.geometry.dispose();
    mesh = undefined;
  }
  if (state.camera) aim(volume, state.camera.slice(0, 3), state.camera.slice(3, 6));
  syncBandMenu(volume);
  changed();
}

// ---- wiring ----
function onInput(id: string, f: () => void, event = "input") {
  $(id).addEventListener(event, () => {
    f();
    changed();
  });
}
onInput("iso", () => (state.iso = round(Number(iso.value))));
onInput("iso-text", () => {
  const v = Number(isoText.value);
  if (Number.isFinite(v)) state.iso = round(v);
}, "change");
onInput("band", () => (state.band = undefined), "change");
onInput("full", () => (state.full = $<HTMLInputElement>("full").checked), "change");
onInput("max-box", () => (state.maxBox = Number($<HTMLSelectElement>("max-box").value)), "change");
onInput("min-component", () => (state.minComponent = Math.max(0, Math.round(Number($<HTMLInputElement>("min-component").value) || 0))), "change");
onInput("normals", () => (state.normals = $<HTMLInputElement>("normals").checked), "change");
onInput("time", () => {
  state.time = Number(time.value);
  $("time-text").textContent = state.time.toFixed(2);
});
onInput("roi", () => {
  const v = volume!;
  if ($<HTMLInputElement>("roi").checked) {
    const d = v.dims.map(Number);
    const lo = d.map((n, a) => (a < 3 ? Math.floor(n / 4) : 0));
    const hi = d.map((n, a) => (a < 3 ? Math.max(lo[a] + 1, Math.floor((3 * n) / 4)) : n - 1));
    state.roi = [lo, hi];
  } else {
    state.roi = undefined;
  }
}, "change");
onInput("interval", () => {
  const v = volume!;
  if ($<HTMLInputElement>("interval").checked) {
    const c = isovalueOf(state, v), w = 0.05 * (v.maxValue - v.minValue);
    state.interval = [round(c - w), round(c + w)];
  } else {
    state.interval = undefined;
  }
}, "change");
for (const id of ["interval-lo", "interval-hi"]) {
  onInput(id, () => {
    const lo = Number($<HTMLInputElement>("interval-lo").value), hi = Number($<HTMLInputElement>("interval-hi").value);
    if (Number.isFinite(lo) && Number.isFinite(hi) && lo < hi) state.interval = [lo, hi];
  }, "change");
}
onInput("morph", () => (state.morph = Number($<HTMLInputElement>("morph").value)));
onInput("boundary", () => (state.boundary = $<HTMLInputElement>("boundary").checked), "change");
for (const [id, key] of [["wireframe", "wireframe"], ["flat", "flat"]] as const) {
  $(id).addEventListener("change", () => {
    state[key] = $<HTMLInputElement>(id).checked;
    if (mesh && key === "flat" && !state.flat) addNormals(mesh.geometry);
    saveState();
    syncControls();
    render();
  });
}
$("volume").addEventListener("change", () => selectVolume($<HTMLSelectElement>("volume").value, true));
let playing = 0;
$("play").addEventListener("click", () => {
  if (playing) {
    clearInterval(playing);
    playing = 0;
    $("play").textContent = "▶";
    return;
  }
  $("play").textContent = "⏸";
  playing = window.setInterval(() => {
    const t0 = Number(time.min), t1 = Number(time.max);
    let t = (state.time ?? t0) + (t1 - t0) / 48;
    if (t > t1) t = t0;
    state.time = t;
    changed();
  }, 250);
});
// The view's mesh as one Draco stream (a .drc file holds one; the view's
// came in parts), or as a glTF binary the server writes (Draco inside, the
// volume's affine as its node matrix).
async function download(glb: boolean) {
  if (!volume || !mesh) return;
  const request = create(ExtractRequestSchema, { ...extractRequestOf(state, volume), dracoParts: 1, progress: false, glb } as never);
  const chunks: Uint8Array[] = [];
  try {
    for await (const m of client.extract(request)) if (m.part.case === "chunk") chunks.push(m.part.value);
  } catch (e) {
    showError(`the download failed: ${errorText(e)}`);
    return;
  }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob(chunks as BlobPart[], { type: "application/octet-stream" }));
  a.download = `${state.volume}-${isovalueOf(state, volume!).toPrecision(4)}.${glb ? "glb" : "drc"}`;
  a.click();
  URL.revokeObjectURL(a.href);
}
$("download").addEventListener("click", () => download(false));
$("download-glb").addEventListener("click", () => download(true));

async function start() {
  try {
    volumes = (await client.listVolumes({})).volumes;
  } catch (e) {
    showError(`cannot list the volumes: ${errorText(e)}`);
    $("status").textContent = "error";
    return;
  }
  const select = $<HTMLSelectElement>("volume");
  for (const v of volumes) select.add(new Option(`${v.id} (${v.dimension}D ${v.dims.join("×")})`, v.id));
  await selectVolume(state.volume, false);
}
start();
