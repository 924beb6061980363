// Framing a box: three.js's own camera, placed where fitBox says, sees every
// corner inside the view with the margin kept, and no farther off than it
// must be (a corner on the margin's edge), for flat, tall, long and cubic
// boxes, narrow and wide aspects and two fields of view.
import { test } from "node:test";
import assert from "node:assert/strict";

import * as THREE from "three";

import { fitBox } from "../dist/framing.js";

const BOXES = {
  cube: { min: [0, 0, 0], max: [47, 47, 47] },
  flat: { min: [0, 0, 0], max: [127, 127, 15] },
  tall: { min: [-3, -3, 0], max: [12, 12, 127] },
  long: { min: [10, 20, 30], max: [210, 24, 34] },
  spacing: { min: [0, 0, 0], max: [47, 47, 7.05] },
};

// The largest |x| and |y| of the box's corners in normalized device
// coordinates, and the smallest depth in front of the camera.
function projected(box, fit, fovY, aspect, up) {
  const camera = new THREE.PerspectiveCamera(fovY, aspect, 0.001, 1e6);
  camera.up.set(...up);
  camera.position.set(...fit.position);
  camera.lookAt(...fit.target);
  camera.updateMatrixWorld();
  let x = 0, y = 0, depth = Infinity;
  for (let c = 0; c < 8; ++c) {
    const p = new THREE.Vector3(...[0, 1, 2].map((a) => ((c >> a) & 1 ? box.max[a] : box.min[a])));
    depth = Math.min(depth, -p.clone().applyMatrix4(camera.matrixWorldInverse).z);
    p.project(camera);
    x = Math.max(x, Math.abs(p.x));
    y = Math.max(y, Math.abs(p.y));
  }
  return { x, y, depth };
}

test("every corner of the box is in view, the margin kept, and the view is no wider than it must be", () => {
  const direction = [0.45, -0.7, 0.5], up = [0, 0, 1], margin = 0.06;
  for (const [name, box] of Object.entries(BOXES)) {
    for (const aspect of [0.34, 1, 800 / 760, 2.5]) {
      for (const fovY of [40, 90]) {
        const fit = fitBox(box, { fovY, aspect, direction, up, margin });
        const { x, y, depth } = projected(box, fit, fovY, aspect, up);
        const at = `${name} at aspect ${aspect}, fov ${fovY}: x ${x}, y ${y}`;
        assert.ok(depth > 0, `${at}: a corner behind the camera`);
        assert.ok(x <= 1 - margin + 1e-9 && y <= 1 - margin + 1e-9, `${at}: outside the view's ${1 - margin}`);
        assert.ok(Math.max(x, y) >= 1 - margin - 1e-9, `${at}: farther off than needed`);
      }
    }
  }
});

test("the camera looks at the box's centre from the direction asked for", () => {
  const fit = fitBox(BOXES.long, { fovY: 40, aspect: 1.5, direction: [0, -2, 2], up: [0, 0, 1], margin: 0.05 });
  assert.deepEqual(fit.target, [110, 22, 32]);
  const d = fit.position.map((p, a) => (p - fit.target[a]) / fit.distance);
  [0, -Math.SQRT1_2, Math.SQRT1_2].forEach((c, a) => assert.ok(Math.abs(d[a] - c) < 1e-12, `direction ${d}`));
  // A narrower view needs the camera farther off; a box of no size is seen from 1 unit.
  assert.ok(fitBox(BOXES.long, { fovY: 40, aspect: 0.5, direction: [0, -2, 2], up: [0, 0, 1], margin: 0.05 }).distance > fit.distance);
  assert.equal(fitBox({ min: [1, 2, 3], max: [1, 2, 3] }, { fovY: 40, aspect: 1, direction: [1, 0, 0], up: [0, 0, 1], margin: 0 }).distance, 1);
});
