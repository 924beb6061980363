// Framing: where a perspective camera, looking from a given direction at a
// box's centre, sees the whole box, for any field of view and aspect ratio.
// Pure arithmetic on [x, y, z] arrays (no three.js), so that it can be
// tested in Node (test/framing.test.mjs).
export type Vec3 = [number, number, number];
export interface Box { min: Vec3; max: Vec3 }

const dot = (a: Vec3, b: Vec3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a: Vec3): Vec3 => {
  const n = Math.hypot(...a);
  return [a[0] / n, a[1] / n, a[2] / n];
};

export const boxCenter = (b: Box): Vec3 => [0, 1, 2].map((a) => (b.min[a] + b.max[a]) / 2) as Vec3;
export const boxDiagonal = (b: Box) => Math.hypot(...[0, 1, 2].map((a) => b.max[a] - b.min[a]));

export interface View {
  fovY: number;      // the vertical field of view, degrees
  aspect: number;    // width / height
  direction: Vec3;   // from the target towards the camera (any length)
  up: Vec3;          // not parallel to direction
  margin: number;    // the share of each half of the view kept free, e.g. 0.05
}

// The camera position that looks at the box's centre from `direction` with
// every corner of the box inside the view, the margin kept, and the
// nearest distance at which that holds: for a corner q (from the centre) at
// right / up offsets x, y and depth s towards the camera, the camera at
// distance D sees it at x / (D - s) of its depth, so D >= s + |x| / tan(h)
// and D >= s + |y| / tan(v), h and v the half angles with the margin. A box
// of no size is seen from 1 unit away.
export function fitBox(box: Box, view: View): { position: Vec3; target: Vec3; distance: number } {
  const target = boxCenter(box);
  const d = unit(view.direction);
  const right = unit(cross([-d[0], -d[1], -d[2]], view.up));
  const up = cross(right, [-d[0], -d[1], -d[2]]);
  const tanV = Math.tan((view.fovY * Math.PI) / 360) * (1 - view.margin);
  const tanH = tanV * view.aspect;
  let distance = 0;
  for (let corner = 0; corner < 8; ++corner) {
    const q = [0, 1, 2].map((a) => ((corner >> a) & 1 ? box.max[a] : box.min[a]) - target[a]) as Vec3;
    const s = dot(q, d);
    distance = Math.max(distance, s + Math.abs(dot(q, right)) / tanH, s + Math.abs(dot(q, up)) / tanV);
  }
  if (!(distance > 0)) distance = 1;
  return { position: [0, 1, 2].map((a) => target[a] + distance * d[a]) as Vec3, target, distance };
}
