// A volume's grid in the world: vertex indices to world positions (origin +
// spacing * index, as the server's meshes are), the grid's world box, and
// the ROI (a vertex index box) from two corners dragged in the world.
import type { Box, Vec3 } from "./framing.js";

// The part of VolumeInfo this needs.
export interface Grid { dimension: number; dims: readonly bigint[]; origin: readonly number[]; spacing: readonly number[] }

// The world position of vertex index p (x, y, z).
export function toWorld(v: Grid, p: readonly number[]): Vec3 {
  return [0, 1, 2].map((a) => (v.origin[a] ?? 0) + (v.spacing[a] ?? 1) * p[a]) as Vec3;
}

export function worldBox(v: Grid): Box {
  return { min: toWorld(v, [0, 0, 0]), max: toWorld(v, v.dims.map((n) => Number(n) - 1)) };
}

// The ROI a new one starts with: the middle half of each space axis, every
// time step.
export function defaultRoi(v: Grid): [number[], number[]] {
  const d = v.dims.map(Number);
  const lo = d.map((n, a) => (a < 3 ? Math.floor(n / 4) : 0));
  const hi = d.map((n, a) => (a < 3 ? Math.max(lo[a] + 1, Math.floor((3 * n) / 4)) : n - 1));
  return [lo, hi];
}

// The ROI with corners at the grid vertices nearest to world points a and b:
// at least one cell wide, inside the grid, every time step of a 4D volume.
export function roiOfCorners(v: Grid, a: Vec3, b: Vec3): [number[], number[]] {
  const index = (p: Vec3, axis: number) =>
    Math.min(Number(v.dims[axis]) - 1, Math.max(0, Math.round((p[axis] - (v.origin[axis] ?? 0)) / (v.spacing[axis] ?? 1))));
  const lo: number[] = [], hi: number[] = [];
  for (let axis = 0; axis < 3; ++axis) {
    const i = index(a, axis), j = index(b, axis);
    const l = Math.min(i, j, Number(v.dims[axis]) - 2), h = Math.max(i, j, l + 1);
    lo.push(Math.max(0, l));
    hi.push(h);
  }
  if (v.dimension === 4) {
    lo.push(0);
    hi.push(Number(v.dims[3]) - 1);
  }
  return [lo, hi];
}
