// vertexNormals gives three's BufferGeometry.computeVertexNormals numbers
// (the viewer's smooth shading used three's until it took too long).
import { test } from "node:test";
import assert from "node:assert/strict";
import * as THREE from "three";

import { vertexNormals } from "../dist/normals.js";

function threeNormals(position, index) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(position, 3));
  g.setIndex(new THREE.BufferAttribute(index, 1));
  g.computeVertexNormals();
  return g.getAttribute("normal").array;
}

test("random meshes: the normals of three's computeVertexNormals", () => {
  let seed = 7;
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  for (let trial = 0; trial < 50; ++trial) {
    const points = 1 + Math.floor(random() * 40), triangles = Math.floor(random() * 60);
    const position = new Float32Array(3 * points).map(() => random() * 10 - 5);
    // Some points of no triangle, some degenerate triangles (a repeated corner).
    const index = new Uint32Array(3 * triangles).map(() => Math.floor(random() * points));
    const ours = vertexNormals(position, index), theirs = threeNormals(position, index);
    assert.equal(ours.length, theirs.length);
    for (let i = 0; i < ours.length; ++i) assert.ok(Math.abs(ours[i] - theirs[i]) <= 1e-6, `trial ${trial}, ${i}: ${ours[i]} ${theirs[i]}`);
  }
});

test("a tetrahedron's corners point outwards, a lone point gets 0", () => {
  const position = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5]);
  // Outward (counter-clockwise seen from outside) faces.
  const index = new Uint32Array([0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
  const n = vertexNormals(position, index);
  const centre = [0.25, 0.25, 0.25];
  for (let p = 0; p < 4; ++p) {
    const out = [0, 1, 2].reduce((s, a) => s + n[3 * p + a] * (position[3 * p + a] - centre[a]), 0);
    assert.ok(out > 0, `corner ${p}`);
    assert.ok(Math.abs(Math.hypot(n[3 * p], n[3 * p + 1], n[3 * p + 2]) - 1) < 1e-6);
  }
  assert.deepEqual([...n.slice(12)], [0, 0, 0]);
});
