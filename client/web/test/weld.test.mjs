// weldParts: parts of a mesh, each with its points in its own order (as
// Draco decodes them) and some seam points split in two (as Draco splits
// points whose triangle fan a cut breaks), weld back to the mesh.
import { test } from "node:test";
import assert from "node:assert/strict";

import { weldParts } from "../dist/weld.js";

// An n x n height field of triangles on a lattice (positions k / 8).
function grid(n) {
  const position = [], index = [];
  for (let y = 0; y <= n; ++y) for (let x = 0; x <= n; ++x) position.push(x / 8, y / 8, ((x * 7 + y * 3) % 5) / 8);
  const id = (x, y) => y * (n + 1) + x;
  for (let y = 0; y < n; ++y) {
    for (let x = 0; x < n; ++x) index.push(id(x, y), id(x + 1, y), id(x + 1, y + 1), id(x, y), id(x + 1, y + 1), id(x, y + 1));
  }
  return { position: new Float32Array(position), index };
}

// The triangles by corner positions, rotated to start at the smallest (keeps orientation).
function trianglesByPosition(m) {
  const key = (i) => [0, 1, 2].map((a) => m.position[3 * i + a]).join(",");
  const out = [];
  for (let t = 0; t < m.index.length; t += 3) {
    const c = [0, 1, 2].map((k) => key(m.index[t + k]));
    const s = c.indexOf([...c].sort()[0]);
    out.push([...c.slice(s), ...c.slice(0, s)].join(" "));
  }
  return out.sort();
}

// Splits `m`'s triangles into `k` slabs of rows, each with its used points
// in a scrambled order; `split` seam points get a second copy in their part.
function parts(m, k, n, split, normals) {
  const rows = 2 * n;  // triangles per row
  const out = [];
  for (let p = 0; p < k; ++p) {
    const tris = [];
    for (let t = Math.floor((n * p) / k) * rows; t < Math.floor((n * (p + 1)) / k) * rows; ++t) tris.push(t);
    const used = [...new Set(tris.flatMap((t) => [0, 1, 2].map((c) => m.index[3 * t + c])))];
    used.sort((a, b) => ((a * 2654435761) % 1000) - ((b * 2654435761) % 1000));  // scrambled
    const local = new Map(used.map((v, i) => [v, i]));
    const position = used.flatMap((v) => [0, 1, 2].map((a) => m.position[3 * v + a]));
    const index = tris.flatMap((t) => [0, 1, 2].map((c) => local.get(m.index[3 * t + c])));
    // A seam point's copy, used by its first triangle.
    for (let s = 0; s < split && p > 0; ++s) {
      const corner = s * 6;
      position.push(...position.slice(3 * index[corner], 3 * index[corner] + 3));
      index[corner] = position.length / 3 - 1;
    }
    const part = { position: new Float32Array(position), index: Uint32Array.from(index) };
    if (normals) part.normal = part.position.map((v, i) => (i % 3 === 2 ? 1 : 0));
    out.push(part);
  }
  return out;
}

test("parts weld back to the mesh: its points once each, its triangles", () => {
  for (const [n, k, split] of [[12, 2, 0], [40, 3, 4], [25, 7, 2], [9, 1, 0]]) {
    const m = grid(n);
    const welded = weldParts(parts(m, k, n, split, false));
    assert.equal(welded.position.length, m.position.length, `${n} ${k}`);
    assert.equal(welded.index.length, m.index.length);
    assert.deepEqual(trianglesByPosition(welded), trianglesByPosition(m));
    assert.equal(welded.normal, undefined);
  }
});

test("normals come along with their points", () => {
  const m = grid(20);
  const welded = weldParts(parts(m, 3, 20, 0, true));
  assert.equal(welded.normal.length, welded.position.length);
  for (let i = 0; i < welded.normal.length; ++i) assert.equal(welded.normal[i], i % 3 === 2 ? 1 : 0);
});

test("points inside no other part's box are not looked up, even when they coincide", () => {
  // Two parts far apart, the first with a point twice: kept twice, as a
  // single Draco stream would keep it.
  const a = { position: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0]), index: [0, 1, 2, 3, 2, 1] };
  const b = { position: new Float32Array([5, 5, 5, 6, 5, 5, 5, 6, 5]), index: [0, 1, 2] };
  const welded = weldParts([a, b]);
  assert.equal(welded.position.length / 3, 7);
  assert.deepEqual([...welded.index], [0, 1, 2, 3, 2, 1, 4, 5, 6]);
});
