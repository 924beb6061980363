// The page's panel (www/index.html): the controls written from the view's
// state and read back into it on input, the volume list and histogram, the
// progress bar, errors, and the answer's header (triangles, bytes, latency,
// caches, stage times).
import { CacheResult, type ExtractHeader, type VolumeInfo } from "../gen/ariso/v1/isosurface_pb.js";
import { defaultRoi } from "./volume_space.js";
import { isovalueOf, round, type ViewState } from "./view_state.js";

export const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const input = (id: string) => $<HTMLInputElement>(id);

// Milliseconds from the input event: until the header (of which `server`:
// the server's own stage times), then the chunks, the decode, upload + draw.
export interface Timing { request: number; server: number; transfer: number; decode: number; upload: number; total: number }

// What the panel says for each cache answer (tests and users read these;
// ariso-client's are the same: proto/extract_text.h). Every CacheResult has
// one, or this does not compile.
const CACHE_NAMES = {
  [CacheResult.UNSPECIFIED]: "unused",
  [CacheResult.NOT_USED]: "unused",
  [CacheResult.HIT]: "hit",
  [CacheResult.MISS]: "miss",
} satisfies Record<CacheResult, string>;

export function showError(message: string) {
  const e = $("error");
  e.textContent = message;
  e.hidden = message === "";
}

export function showStatus(status: "loading" | "ready" | "error") {
  $("status").textContent = status;
}

// The progress bar: shown with no value until the first progress message,
// hidden when the answer is in (or failed).
export function showProgress(fraction: number | "waiting" | "done", stage = "") {
  const bar = $<HTMLProgressElement>("progress");
  bar.hidden = fraction === "done";
  if (fraction === "waiting") bar.removeAttribute("value");
  else if (fraction !== "done") bar.value = fraction;
  $("stage").textContent = fraction === "waiting" ? "waiting" : stage;
}

export function showVolumes(volumes: VolumeInfo[]) {
  const select = $<HTMLSelectElement>("volume");
  for (const v of volumes) select.add(new Option(`${v.id} (${v.dimension}D ${v.dims.join("×")})`, v.id));
}

export function showVolume(v: VolumeInfo) {
  $<HTMLSelectElement>("volume").value = v.id;
  $("volume-info").textContent =
    `${v.dimension}D ${v.dims.join("×")} ${v.scalarType}, values ${v.minValue.toPrecision(4)} .. ` +
    `${v.maxValue.toPrecision(4)}${v.description ? ` — ${v.description}` : ""}`;
}

function drawHistogram(state: ViewState, v: VolumeInfo) {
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

// The band menu's width, a fraction of the value range (0: no band).
export const bandWidth = () => Number($<HTMLSelectElement>("band").value);

// The band menu shows the state's band width (a width from a shared URL
// that the menu lacks is added to it).
export function showBandWidth(state: ViewState, v: VolumeInfo) {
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

// Every control as the state says.
export function showState(state: ViewState, v: VolumeInfo) {
  const value = isovalueOf(state, v);
  const iso = input("iso");
  iso.min = String(v.minValue);
  iso.max = String(v.maxValue);
  iso.step = String((v.maxValue - v.minValue) / 1000 || 1);
  iso.value = String(value);
  input("iso-text").value = String(round(value));
  showBandWidth(state, v);
  input("full").checked = state.full;
  $<HTMLSelectElement>("max-box").value = String(state.maxBox);
  input("min-component").value = String(state.minComponent);
  input("wireframe").checked = state.wireframe;
  input("flat").checked = state.flat;
  input("normals").checked = state.normals;
  input("roi").checked = state.roi !== undefined;
  input("interval").checked = state.interval !== undefined;
  $("time-row").hidden = v.dimension !== 4;
  if (v.dimension === 4) {
    const time = input("time");
    const t0 = v.origin[3] ?? 0, t1 = t0 + (v.spacing[3] ?? 1) * (Number(v.dims[3]) - 1);
    time.min = String(t0);
    time.max = String(t1);
    time.step = String((v.spacing[3] ?? 1) / 4);  // quarter frames
    time.value = String(state.time ?? t0);
    $("time-text").textContent = Number(time.value).toFixed(2);
  }
  $("interval-row").hidden = state.interval === undefined;
  if (state.interval) {
    input("interval-lo").value = String(round(state.interval[0]));
    input("interval-hi").value = String(round(state.interval[1]));
    input("morph").value = String(state.morph);
    input("boundary").checked = state.boundary;
    input("morph").disabled = state.boundary;
  }
  drawHistogram(state, v);
}

export function showRoi(roi: [number[], number[]]) {
  $("roi-text").textContent = `[${roi[0].join(", ")}] – [${roi[1].join(", ")}]`;
}

export function showHeader(h: ExtractHeader, triangles: number, bytes: number, t: Timing) {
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
  showStatus("ready");
}

// What the panel's inputs call on: the state they write into (a getter: a
// new volume brings a new state), the volume shown, and what follows.
export interface PanelActions {
  state(): ViewState;
  volume(): VolumeInfo;
  changed(): void;             // the state asks for a new mesh
  restyled(): void;            // the state changed the display only
  volumeChosen(id: string): void;
  download(glb: boolean): void;
}

// Wires every input of the panel to the state.
export function bindPanel(a: PanelActions) {
  const on = (id: string, f: (s: ViewState) => void, event = "input") =>
    $(id).addEventListener(event, () => {
      f(a.state());
      a.changed();
    });
  on("iso", (s) => (s.iso = round(Number(input("iso").value))));
  on("iso-text", (s) => {
    const v = Number(input("iso-text").value);
    if (Number.isFinite(v)) s.iso = round(v);
  }, "change");
  on("band", (s) => (s.band = undefined), "change");
  on("full", (s) => (s.full = input("full").checked), "change");
  on("max-box", (s) => (s.maxBox = Number($<HTMLSelectElement>("max-box").value)), "change");
  on("min-component", (s) => (s.minComponent = Math.max(0, Math.round(Number(input("min-component").value) || 0))), "change");
  on("normals", (s) => (s.normals = input("normals").checked), "change");
  on("time", (s) => {
    s.time = Number(input("time").value);
    $("time-text").textContent = s.time.toFixed(2);
  });
  on("roi", (s) => (s.roi = input("roi").checked ? defaultRoi(a.volume()) : undefined), "change");
  on("interval", (s) => {
    const v = a.volume();
    if (input("interval").checked) {
      const c = isovalueOf(s, v), w = 0.05 * (v.maxValue - v.minValue);
      s.interval = [round(c - w), round(c + w)];
    } else {
      s.interval = undefined;
    }
  }, "change");
  for (const id of ["interval-lo", "interval-hi"]) {
    on(id, (s) => {
      const lo = Number(input("interval-lo").value), hi = Number(input("interval-hi").value);
      if (Number.isFinite(lo) && Number.isFinite(hi) && lo < hi) s.interval = [lo, hi];
    }, "change");
  }
  on("morph", (s) => (s.morph = Number(input("morph").value)));
  on("boundary", (s) => (s.boundary = input("boundary").checked), "change");
  for (const key of ["wireframe", "flat"] as const) {
    $(key).addEventListener("change", () => {
      a.state()[key] = input(key).checked;
      a.restyled();
    });
  }
  $("volume").addEventListener("change", () => a.volumeChosen($<HTMLSelectElement>("volume").value));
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
      const time = input("time");
      const t0 = Number(time.min), t1 = Number(time.max);
      const s = a.state();
      let t = (s.time ?? t0) + (t1 - t0) / 48;
      if (t > t1) t = t0;
      s.time = t;
      a.changed();
    }, 250);
  });
  $("download").addEventListener("click", () => a.download(false));
  $("download-glb").addEventListener("click", () => a.download(true));
}
