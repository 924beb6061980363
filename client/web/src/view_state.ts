// The viewer's state, and its form in the URL query, so that a view can be
// shared and reloaded: ?volume=genus2&iso=0.05&band=0.1&... Unknown or
// malformed parameters are ignored (the defaults stand). Also what a state
// asks of the server: its isovalue, band and ExtractRequest.
export interface ViewState {
  volume: string;
  iso?: number;            // unset: the volume's default isovalue
  band?: [number, number]; // a monotonicity band [lo, hi] holding iso: new isovalues in it reuse its partition
  full: boolean;           // full resolution instead of adaptive
  maxBox: number;          // 0: the server's default
  minComponent: number;    // 0: keep every component
  roi?: [number[], number[]];  // vertex index box (lo, hi inclusive), full resolution inside
  time?: number;           // 4D: the slice's time (index units)
  interval?: [number, number];  // an interval volume's isovalues
  morph: number;           // the interval's surface at lo + morph * (hi - lo)
  boundary: boolean;       // the interval volume's boundary instead of a morph
  wireframe: boolean;
  flat: boolean;
  normals: boolean;        // vertex normals from the server
  camera?: number[];       // position (3) and target (3)
  parts: number;           // Draco streams the server may split a mesh into (1..16; weld.ts)
  speed?: number;          // Draco speed 0..10 (absent: the server's default, 8)
}

// Every field of the state with its default, the optional ones (absent by
// default) as undefined: the type makes this list each field of ViewState,
// so that STATE_KEYS has them all (test/view_state.test.mjs goes over it).
const FIELD_DEFAULTS: { [K in keyof Required<ViewState>]: ViewState[K] } = {
  volume: "",
  iso: undefined,
  band: undefined,
  full: false,
  maxBox: 0,
  minComponent: 0,
  roi: undefined,
  time: undefined,
  interval: undefined,
  morph: 0.5,
  boundary: false,
  wireframe: false,
  flat: false,
  normals: false,
  camera: undefined,
  parts: 4,
  speed: undefined,
};
export const STATE_KEYS = Object.keys(FIELD_DEFAULTS) as (keyof ViewState)[];

// The state of an empty query: the defaults, no optional field.
export const DEFAULT_STATE: ViewState = withoutUndefined({ ...FIELD_DEFAULTS });

function withoutUndefined(s: ViewState): ViewState {
  for (const key of Object.keys(s) as (keyof ViewState)[]) if (s[key] === undefined) delete s[key];
  return s;
}

function numbers(text: string | null, count: number): number[] | undefined {
  if (text === null) return undefined;
  const values = text.split(",").map(Number);
  return values.length === count && values.every(Number.isFinite) ? values : undefined;
}

function number(text: string | null): number | undefined {
  if (text === null || text.trim() === "") return undefined;
  const v = Number(text);
  return Number.isFinite(v) ? v : undefined;
}

export function parseState(query: string): ViewState {
  const p = new URLSearchParams(query);
  const s: ViewState = { ...DEFAULT_STATE };
  s.volume = p.get("volume") ?? "";
  s.iso = number(p.get("iso"));
  const band = numbers(p.get("band"), 2);
  if (band && band[0] <= band[1]) s.band = [band[0], band[1]];
  s.full = p.get("full") === "1";
  s.maxBox = Math.max(0, Math.round(number(p.get("maxbox")) ?? 0));
  s.minComponent = Math.max(0, Math.round(number(p.get("mincomp")) ?? 0));
  const roi = p.get("roi")?.split(";");
  if (roi?.length === 2) {
    const n = roi[0].split(",").length;
    const lo = numbers(roi[0], n), hi = numbers(roi[1], n);
    if (lo && hi && lo.length >= 3) s.roi = [lo.map(Math.round), hi.map(Math.round)];
  }
  s.time = number(p.get("time"));
  const interval = numbers(p.get("interval"), 2);
  if (interval && interval[0] < interval[1]) s.interval = [interval[0], interval[1]];
  s.morph = Math.min(1, Math.max(0, number(p.get("morph")) ?? 0.5));
  s.boundary = p.get("bound") === "1";
  s.wireframe = p.get("wire") === "1";
  s.flat = p.get("flat") === "1";
  s.normals = p.get("normals") === "1";
  s.camera = numbers(p.get("cam"), 6);
  s.parts = Math.min(16, Math.max(1, Math.round(number(p.get("parts")) ?? DEFAULT_STATE.parts)));
  const speed = number(p.get("speed"));
  if (speed !== undefined) s.speed = Math.min(10, Math.max(0, Math.round(speed)));
  return withoutUndefined(s);
}

// Numbers as the URL holds them (6 significant digits). The viewer rounds
// what it puts in the state the same way, so that a reloaded view asks for
// exactly the same band and isovalue, and hits the same cache entries.
export const round = (v: number) => Number(v.toPrecision(6));

export function formatState(s: ViewState): string {
  const p = new URLSearchParams();
  p.set("volume", s.volume);
  if (s.iso !== undefined) p.set("iso", String(round(s.iso)));
  if (s.band) p.set("band", s.band.map(round).join(","));
  if (s.full) p.set("full", "1");
  if (s.maxBox > 0) p.set("maxbox", String(s.maxBox));
  if (s.minComponent > 0) p.set("mincomp", String(s.minComponent));
  if (s.roi) p.set("roi", `${s.roi[0].join(",")};${s.roi[1].join(",")}`);
  if (s.time !== undefined) p.set("time", String(round(s.time)));
  if (s.interval) p.set("interval", s.interval.map(round).join(","));
  if (s.interval && s.morph !== 0.5) p.set("morph", String(round(s.morph)));
  if (s.interval && s.boundary) p.set("bound", "1");
  if (s.wireframe) p.set("wire", "1");
  if (s.flat) p.set("flat", "1");
  if (s.parts !== DEFAULT_STATE.parts) p.set("parts", String(s.parts));
  if (s.speed !== undefined) p.set("speed", String(s.speed));
  if (s.normals) p.set("normals", "1");
  if (s.camera) p.set("cam", s.camera.map((v) => round(v)).join(","));
  return p.toString();
}

// The band a request asks for, of `width` (a fraction of the value range;
// none for 0, full resolution or an interval volume): the state's band while
// the isovalue stays inside it (so that its flags and partition are reused),
// else one centred on the isovalue.
export function bandOf(s: ViewState, v: { defaultIsovalue?: number; minValue: number; maxValue: number },
                       width: number): [number, number] | undefined {
  if (!(width > 0) || s.full || s.interval) return undefined;
  const value = isovalueOf(s, v), w = width * (v.maxValue - v.minValue);
  if (s.band && value >= s.band[0] && value <= s.band[1] && Math.abs(s.band[1] - s.band[0] - w) <= 1e-4 * w) return s.band;
  return [round(value - w / 2), round(value + w / 2)];
}

// The isovalue shown: the state's, else the volume's default, else the
// middle of its range.
export function isovalueOf(s: ViewState, v: { defaultIsovalue?: number; minValue: number; maxValue: number }): number {
  return s.iso ?? v.defaultIsovalue ?? (v.minValue + v.maxValue) / 2;
}

// The ExtractRequest of a view (as a message init object): progress on, the
// mesh in up to `parts` Draco streams (encoded at once on the server,
// decoded at once here and welded: weld.ts), a 4D volume sliced at `time`
// (0 unless set), an interval volume's boundary or its surface at `morph`.
export function extractRequestOf(s: ViewState, v: { id: string; dimension: number; defaultIsovalue?: number;
                                                    minValue: number; maxValue: number }) {
  const request: Record<string, unknown> = {
    volumeId: v.id,
    isovalue: isovalueOf(s, v),
    full: s.full,
    maxBox: s.maxBox,
    minComponent: BigInt(s.minComponent),
    normals: s.normals,
    progress: true,
    dracoParts: s.parts,
  };
  if (s.speed !== undefined) request.dracoSpeed = s.speed;
  if (s.interval) {
    request.isovalue = 0;
    request.intervalIsovalues = [...s.interval];
    if (s.boundary) request.intervalBoundary = true;
    else request.time = s.morph;
  } else if (v.dimension === 4) {
    request.time = s.time ?? 0;
  }
  if (s.band && !s.full && !s.interval) request.band = { lo: s.band[0], hi: s.band[1] };
  if (s.roi && !s.full) request.roi = { lo: s.roi[0].map(BigInt), hi: s.roi[1].map(BigInt) };
  return request;
}
