// The view's URL form: what is written reads back the same, and malformed
// parameters fall back to the defaults.
import { test } from "node:test";
import assert from "node:assert/strict";

import { DEFAULT_STATE, STATE_KEYS, bandOf, extractRequestOf, formatState, parseState } from "../dist/view_state.js";

// A value other than the default for each field of the state, with the
// fields it needs to reach the URL (morph and boundary are an interval
// volume's).
const VARIED = {
  volume: { value: "head" },
  iso: { value: 1150.5 },
  band: { value: [1100, 1200] },
  full: { value: true },
  maxBox: { value: 16 },
  minComponent: { value: 40 },
  roi: { value: [[1, 2, 3], [40, 50, 60]] },
  time: { value: 3.25 },
  interval: { value: [10, 20] },
  morph: { value: 0.25, needs: { interval: [10, 20] } },
  boundary: { value: true, needs: { interval: [10, 20] } },
  wireframe: { value: true },
  flat: { value: true },
  normals: { value: true },
  camera: { value: [1, 2, 3, 4, 5, 6] },
  parts: { value: 1 },
  speed: { value: 0 },
};

test("every field of the state is varied here", () => {
  // STATE_KEYS comes from the state's type: a new field fails this until
  // VARIED has a value for it.
  assert.deepEqual(Object.keys(VARIED).sort(), [...STATE_KEYS].sort());
});

test("every field survives the URL, each alone and all together", () => {
  const plain = { ...DEFAULT_STATE, volume: "x" };
  assert.deepEqual(parseState(formatState(plain)), plain);
  const all = { ...DEFAULT_STATE };
  for (const key of STATE_KEYS) {
    const { value, needs = {} } = VARIED[key];
    assert.notDeepEqual(value, DEFAULT_STATE[key], `${key}: the varied value is the default`);
    const without = { ...plain, ...needs }, s = { ...without, [key]: value };
    assert.notEqual(formatState(s), formatState(without), `${key} does not reach the URL`);
    assert.deepEqual(parseState(formatState(s)), s, key);
    Object.assign(all, needs, { [key]: value });
  }
  assert.deepEqual(parseState(formatState(all)), all);
});

test("the band follows the isovalue: kept while it is inside, centred on it when it leaves", () => {
  const v = { minValue: 0, maxValue: 10 };
  const s = { ...DEFAULT_STATE, volume: "g", iso: 5 };
  assert.deepEqual(bandOf(s, v, 0.2), [4, 6]);
  assert.deepEqual(bandOf({ ...s, iso: 5.9, band: [4, 6] }, v, 0.2), [4, 6]);
  assert.deepEqual(bandOf({ ...s, iso: 6.5, band: [4, 6] }, v, 0.2), [5.5, 7.5]);
  assert.deepEqual(bandOf({ ...s, band: [4, 6] }, v, 0.1), [4.5, 5.5]);  // a new width
  assert.equal(bandOf(s, v, 0), undefined);
  assert.equal(bandOf({ ...s, full: true }, v, 0.2), undefined);
  assert.equal(bandOf({ ...s, interval: [1, 2] }, v, 0.2), undefined);
});

test("malformed parameters are ignored", () => {
  const s = parseState("volume=v&iso=abc&band=3,1&maxbox=-4&roi=1,2;3&interval=5,5&morph=7&cam=1,2&parts=x");
  assert.deepEqual(s, { ...DEFAULT_STATE, volume: "v", morph: 1 });
  assert.equal(parseState("volume=v&parts=99").parts, 16);
  assert.equal(parseState("volume=v&speed=12").speed, 10);
  assert.equal(parseState("volume=v&speed=x").speed, undefined);
});

test("the request of a view", () => {
  const v3 = { id: "g", dimension: 3, minValue: 0, maxValue: 10 };
  const r = extractRequestOf({ ...DEFAULT_STATE, volume: "g", band: [4, 6], roi: [[0, 0, 0], [5, 5, 5]] }, v3);
  assert.equal(r.isovalue, 5);  // the middle of the range
  assert.deepEqual(r.band, { lo: 4, hi: 6 });
  assert.equal(r.dracoParts, 4);
  assert.equal(extractRequestOf({ ...DEFAULT_STATE, volume: "g", parts: 1 }, v3).dracoParts, 1);
  assert.equal(r.dracoSpeed, undefined);  // the server's default
  assert.equal(extractRequestOf({ ...DEFAULT_STATE, volume: "g", speed: 5 }, v3).dracoSpeed, 5);
  assert.deepEqual(r.roi, { lo: [0n, 0n, 0n], hi: [5n, 5n, 5n] });
  assert.equal(r.progress, true);
  assert.equal(r.time, undefined);
  const full = extractRequestOf({ ...DEFAULT_STATE, volume: "g", full: true, band: [4, 6] }, v3);
  assert.equal(full.band, undefined);  // a band or ROI with full resolution is refused by the server
  const v4 = { id: "s", dimension: 4, minValue: 0, maxValue: 2, defaultIsovalue: 0.5 };
  assert.equal(extractRequestOf({ ...DEFAULT_STATE, volume: "s" }, v4).time, 0);
  assert.equal(extractRequestOf({ ...DEFAULT_STATE, volume: "s" }, v4).isovalue, 0.5);
  const interval = extractRequestOf({ ...DEFAULT_STATE, volume: "g", interval: [1, 2], morph: 0.25 }, v3);
  assert.deepEqual(interval.intervalIsovalues, [1, 2]);
  assert.equal(interval.time, 0.25);
  assert.equal(interval.intervalBoundary, undefined);
  const bounded = extractRequestOf({ ...DEFAULT_STATE, volume: "g", interval: [1, 2], boundary: true }, v3);
  assert.equal(bounded.intervalBoundary, true);
  assert.equal(bounded.time, undefined);
});
