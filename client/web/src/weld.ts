// One indexed triangle mesh from the Draco parts of an Extract answer
// (ExtractRequest.draco_parts). The server quantizes every part on one
// lattice, so a point on the seam between two parts has bit-identical
// positions in both. A seam point lies in the bounding boxes of both its
// parts, so only the points inside another part's box are looked up (for
// the server's slabs, a thin layer at each cut), and those that share a
// position become one: the seams close, and so do the points Draco splits
// where a part's triangles around a point do not form one fan. The result
// has the single stream's triangles (and normals, when sent).
//
// Cost: the output arrays, plus a hash table of 1 int32 per slot (at least
// twice the points inside another part's box).

export interface MeshArrays {
  position: Float32Array;  // x, y, z per point
  normal?: Float32Array;   // per point, when every part has normals
  index: Uint32Array;      // three points per triangle
}

export interface PartArrays {
  position: Float32Array;
  normal?: Float32Array;
  index: ArrayLike<number>;
}

// Per part: min x, y, z, max x, y, z.
function boxOf(position: Float32Array): Float64Array {
  let x0 = Infinity, y0 = Infinity, z0 = Infinity, x1 = -Infinity, y1 = -Infinity, z1 = -Infinity;
  for (let i = 0; i < position.length; i += 3) {
    const x = position[i], y = position[i + 1], z = position[i + 2];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
    if (z < z0) z0 = z;
    if (z > z1) z1 = z;
  }
  return new Float64Array([x0, y0, z0, x1, y1, z1]);
}

// 1 for each point of `position` inside one of `boxes`.
function insideAny(position: Float32Array, boxes: Float64Array[]): Uint8Array {
  const out = new Uint8Array(position.length / 3);
  for (const b of boxes) {
    const x0 = b[0], y0 = b[1], z0 = b[2], x1 = b[3], y1 = b[4], z1 = b[5];
    for (let i = 0, p = 0; i < out.length; ++i, p += 3) {
      const x = position[p];
      if (x < x0 || x > x1) continue;
      const y = position[p + 1], z = position[p + 2];
      if (y >= y0 && y <= y1 && z >= z0 && z <= z1) out[i] = 1;
    }
  }
  return out;
}

export function weldParts(parts: PartArrays[]): MeshArrays {
  const normals = parts.every((p) => p.normal !== undefined);
  const boxes = parts.map((p) => boxOf(p.position));
  const near = parts.map((p, k) => insideAny(p.position, boxes.filter((_, j) => j !== k)));
  let points = 0, corners = 0, candidates = 0;
  for (let k = 0; k < parts.length; ++k) {
    points += near[k].length;
    corners += parts[k].index.length;
    for (let i = 0; i < near[k].length; ++i) candidates += near[k][i];
  }
  let shift = 31, size = 2;
  while (size < 2 * candidates) size *= 2, --shift;
  const slots = new Int32Array(size).fill(-1);
  const position = new Float32Array(3 * points);
  const bits = new Uint32Array(position.buffer);
  const normal = normals ? new Float32Array(3 * points) : undefined;
  const index = new Uint32Array(corners);
  // The slot of a position: the one holding it, or the empty one it goes to.
  const slotOf = (x: number, y: number, z: number) => {
    // The product's high bits: the bit patterns of lattice floats differ there.
    let h = Math.imul(x ^ Math.imul(y, 0x85ebca77) ^ Math.imul(z, 0xc2b2ae3d), 0x9e3779b1) >>> shift;
    for (;;) {
      const s = slots[h];
      if (s < 0 || (bits[3 * s] === x && bits[3 * s + 1] === y && bits[3 * s + 2] === z)) return h;
      h = (h + 1) & (size - 1);
    }
  };
  let n = 0, c = 0;
  for (let k = 0; k < parts.length; ++k) {
    const p = parts[k], nearK = near[k], from = p.normal, pi = p.index;
    const pb = new Uint32Array(p.position.buffer, p.position.byteOffset, p.position.length);
    const id = new Uint32Array(nearK.length);
    for (let i = 0; i < id.length; ++i) {
      const x = pb[3 * i], y = pb[3 * i + 1], z = pb[3 * i + 2];
      if (nearK[i]) {
        const h = slotOf(x, y, z);
        if (slots[h] >= 0) {
          id[i] = slots[h];
          continue;
        }
        slots[h] = n;
      }
      bits[3 * n] = x;
      bits[3 * n + 1] = y;
      bits[3 * n + 2] = z;
      if (normal && from) {
        normal[3 * n] = from[3 * i];
        normal[3 * n + 1] = from[3 * i + 1];
        normal[3 * n + 2] = from[3 * i + 2];
      }
      id[i] = n++;
    }
    for (let j = 0; j < pi.length; ++j) index[c++] = id[pi[j]];
  }
  return { position: position.slice(0, 3 * n), normal: normal?.slice(0, 3 * n), index };
}
