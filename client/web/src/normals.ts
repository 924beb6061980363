// Smooth vertex normals of an indexed triangle mesh: at each point, the sum
// of its triangles' cross products (area-weighted), normalized; (0, 0, 0)
// for a point of no triangle. The same numbers as three's
// BufferGeometry.computeVertexNormals, which goes through a Vector3 per
// corner and took 3x as long on a 290,000-triangle mesh (docs/web.md).
// Lengths go through Math.sqrt: V8's Math.hypot took 40 % of the time.
//
// Cost: the output array, 3 float32 per point.
export function vertexNormals(position: Float32Array, index: ArrayLike<number>): Float32Array {
  const n = new Float32Array(position.length);
  for (let t = 0; t + 2 < index.length; t += 3) {
    const a = 3 * index[t], b = 3 * index[t + 1], c = 3 * index[t + 2];
    const ux = position[b] - position[a], uy = position[b + 1] - position[a + 1], uz = position[b + 2] - position[a + 2];
    const vx = position[c] - position[a], vy = position[c + 1] - position[a + 1], vz = position[c + 2] - position[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    n[a] += nx; n[a + 1] += ny; n[a + 2] += nz;
    n[b] += nx; n[b + 1] += ny; n[b + 2] += nz;
    n[c] += nx; n[c + 1] += ny; n[c + 2] += nz;
  }
  for (let i = 0; i < n.length; i += 3) {
    const x = n[i], y = n[i + 1], z = n[i + 2];
    const length = Math.sqrt(x * x + y * y + z * z);
    if (length > 0) {
      n[i] = x / length;
      n[i + 1] = y / length;
      n[i + 2] = z / length;
    }
  }
  return n;
}
