// The ariso viewer's main: wires the panel (panel.ts), the three.js scene
// (scene.ts) and the gateway's mesh stream (mesh_stream.ts) to the view's
// state, which lives in the URL (view_state.ts). An input changes the
// state; the state asks for a mesh (a superseded request is cancelled);
// the mesh is drawn, framed when it is a volume's first, and its header
// shown.
import type { BufferGeometry } from "three";

import type { VolumeInfo } from "../gen/ariso/v1/isosurface_pb.js";
import { boxDiagonal, type Vec3 } from "./framing.js";
import { client, errorText, fetchMeshFile, streamMesh, type StreamedMesh } from "./mesh_stream.js";
import * as panel from "./panel.js";
import { Scene } from "./scene.js";
import { bandOf, extractRequestOf, formatState, isovalueOf, parseState, type ViewState } from "./view_state.js";
import { roiOfCorners, toWorld, worldBox } from "./volume_space.js";

let state: ViewState = parseState(location.search);
let volumes: VolumeInfo[] = [];
let volume: VolumeInfo | undefined;
function saveState() {
  history.replaceState(null, "", `?${formatState(state)}`);
}

// The camera goes into the state (and the URL) once the user moves it, a
// moment after the last move.
let cameraSaveTimer = 0;
const scene = new Scene(panel.$<HTMLCanvasElement>("view"), {
  userCamera(position, target) {
    clearTimeout(cameraSaveTimer);
    cameraSaveTimer = window.setTimeout(() => {
      state.camera = [...position, ...target];
      saveState();
    }, 300);
  },
  handleDrag(corners, done) {
    state.roi = roiOfCorners(volume!, corners[0], corners[1]);
    placeRoi();
    scene.render();
    if (done) changed();
  },
});

// The handles' positions on the page in CSS pixels, for tests that drag them.
(window as unknown as { arisoRoiHandles: () => number[][] }).arisoRoiHandles = () => scene.handlesOnPage();

function placeRoi() {
  const v = volume!;
  const roi = state.full ? undefined : state.roi;
  scene.showRoi(roi && [toWorld(v, roi[0]), toWorld(v, roi[1])], boxDiagonal(worldBox(v)) / 80);
  if (roi) panel.showRoi(roi);
}

// The panel and the scene's style and ROI as the state says.
function showState() {
  panel.showState(state, volume!);
  scene.setStyle(state);
  placeRoi();
}

// ---- requests ----
let inflight: AbortController | undefined;
let requestNumber = 0;
// Whether the camera was framed on a mesh of this volume yet (the first
// mesh with triangles is framed, unless the user placed the camera).
let meshFramed = false;
const timings: panel.Timing[] = [];
(window as unknown as { arisoTimings: panel.Timing[] }).arisoTimings = timings;

async function extract(inputTime: number) {
  const v = volume!;
  inflight?.abort();  // a superseded request is cancelled; the server stops its work
  const abort = new AbortController();
  inflight = abort;
  const number = ++requestNumber;
  panel.showProgress("waiting");
  let answer: StreamedMesh | undefined;
  try {
    answer = await streamMesh(extractRequestOf(state, v), abort.signal, (fraction, stage) => panel.showProgress(fraction, stage));
  } catch (e) {
    if (abort.signal.aborted) return;  // superseded: a newer request runs
    panel.showProgress("done");
    panel.showError(errorText(e));
    panel.showStatus("error");
    return;
  }
  if (number !== requestNumber || !answer) return;
  const received = performance.now();
  let geometry: BufferGeometry;
  try {
    geometry = await answer.geometry();
  } catch (e) {
    panel.showError(`the mesh did not decode: ${e}`);
    return;
  }
  if (number !== requestNumber) return;
  const decoded = performance.now();
  scene.setGeometry(geometry);
  const triangles = geometry.index ? geometry.index.count / 3 : 0;
  if (!meshFramed && triangles > 0 && scene.framing) {
    geometry.computeBoundingBox();
    const b = geometry.boundingBox!;
    scene.frame({ min: b.min.toArray(), max: b.max.toArray() }, worldBox(v));
    meshFramed = true;
  }
  scene.render();
  const drawn = performance.now();
  panel.showProgress("done");
  panel.showError("");
  const timing: panel.Timing = {
    request: answer.headerTime - inputTime,
    server: 1e3 * answer.header.seconds.reduce((sum, s) => sum + s.seconds, 0),
    transfer: received - answer.headerTime,
    decode: decoded - received,
    upload: drawn - decoded,
    total: drawn - inputTime,
  };
  timings.push(timing);
  panel.showHeader(answer.header, triangles, answer.bytes, timing);
}

// Coalesces bursts of input (a dragged slider) into one request per frame:
// an input after a quiet frame asks at once, the later ones of a burst at
// the next frame (waiting for a frame cost up to 17 ms a query).
const FRAME_MS = 1000 / 60;
let pending = 0;
let lastAsked = -Infinity;
function changed() {
  state.band = volume ? bandOf(state, volume, panel.bandWidth()) : undefined;
  saveState();
  showState();
  const inputTime = performance.now();
  cancelAnimationFrame(pending);
  panel.showStatus("loading");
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

// A volume shown, with the state of the URL (fresh: a new state that keeps
// only the display's style). The camera is the state's, else framed on the
// volume until its first mesh comes.
function selectVolume(id: string, fresh: boolean) {
  volume = volumes.find((v) => v.id === id) ?? volumes[0];
  if (!volume) return;
  clearTimeout(cameraSaveTimer);  // a move of the last volume's camera is not this one's
  if (fresh) state = { ...parseState(""), volume: volume.id, wireframe: state.wireframe, flat: state.flat };
  state.volume = volume.id;
  panel.showVolume(volume);
  scene.setGeometry(undefined);
  meshFramed = false;
  const room = worldBox(volume);
  if (state.camera) scene.place(state.camera.slice(0, 3) as Vec3, state.camera.slice(3, 6) as Vec3, room);
  else scene.frame(room, room);
  panel.showBandWidth(state, volume);
  changed();
}

// The view's mesh as one Draco stream (a .drc file holds one; the view's
// came in parts), or as a glTF binary the server writes (Draco inside, the
// volume's affine as its node matrix).
async function download(glb: boolean) {
  if (!volume || !scene.hasMesh) return;
  let file: Blob;
  try {
    file = await fetchMeshFile({ ...extractRequestOf(state, volume), dracoParts: 1, progress: false, glb });
  } catch (e) {
    panel.showError(`the download failed: ${errorText(e)}`);
    return;
  }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(file);
  a.download = `${state.volume}-${isovalueOf(state, volume).toPrecision(4)}.${glb ? "glb" : "drc"}`;
  a.click();
  URL.revokeObjectURL(a.href);
}

panel.bindPanel({
  state: () => state,
  volume: () => volume!,
  changed,
  restyled() {
    saveState();
    showState();
    scene.render();
  },
  volumeChosen: (id) => selectVolume(id, true),
  download,
});

async function start() {
  try {
    volumes = (await client.listVolumes({})).volumes;
  } catch (e) {
    panel.showError(`cannot list the volumes: ${errorText(e)}`);
    panel.showStatus("error");
    return;
  }
  panel.showVolumes(volumes);
  selectVolume(state.volume, false);
}
void start();
