#!/usr/bin/python3
"""Zarr stores larger than a brick's memory, for bench/bricks.sh (never
committed: they go where the caller says, e.g. build/bench-volumes/).
Written chunk by chunk with Debian's python3-zarr 2.13 (Zarr v2, its default
Blosc/LZ4 compressor), so making them needs no more memory than a chunk.

  spheres2g   2048x1024x1024 uint8 (2 GiB), chunks 256^3: six spheres of
              radius 60-220 voxels at random centres (numpy default_rng(7)),
              as a distance field: 100 + 2 * (distance to the nearest sphere's
              surface, negative inside) + Gaussian noise of sigma 3, rounded
              and clipped to uint8. Isovalue 127.5 lies 13.75 voxels outside
              the spheres.
  spheres4d   64 frames of 256^3 float32 (4 GiB), chunks 1x256x256x256
              (one frame each): three spheres of radius 40-80 moving on
              straight lines across the frames, the same distance field in
              float32 (value 100 + 2 * distance + noise sigma 3).
  spheres4d-smooth  the same without the noise (a smooth time-varying field).
  small       256x256x512 uint8 (32 MiB), chunks 64^3, the spheres2g recipe
              at an eighth of the size (radius 8-28): for the memory test.

  bench/make_big_zarr.py OUT_DIR [spheres2g] [spheres4d] [spheres4d-smooth] [small]
A store already there (its .zarray present) is kept.
"""
import os
import sys

import numpy as np
import zarr


def spheres(rng, count, shape, rmin, rmax):
    """Random centres inside `shape` (z, y, x) and radii."""
    centres = np.stack([rng.uniform(0, n, count) for n in shape], axis=1)
    radii = rng.uniform(rmin, rmax, count)
    return centres, radii


def distance_block(lo, shape, centres, radii):
    """Distance to the nearest sphere surface on the block at `lo` (z, y, x)."""
    z, y, x = (np.arange(lo[k], lo[k] + shape[k], dtype=np.float32) for k in range(3))
    d = np.full(shape, np.inf, dtype=np.float32)
    for c, r in zip(centres, radii):
        dz = (z - c[0])[:, None, None] ** 2
        dy = (y - c[1])[None, :, None] ** 2
        dx = (x - c[2])[None, None, :] ** 2
        np.minimum(d, np.sqrt(dz + dy + dx) - np.float32(r), out=d)
    return d


def write_3d(path, shape, chunk, count, rmin, rmax, seed):
    rng = np.random.default_rng(seed)
    centres, radii = spheres(rng, count, shape, rmin, rmax)
    noise = np.random.default_rng(seed + 1)
    a = zarr.open(path, mode="w", shape=shape, chunks=(chunk,) * 3, dtype="u1")
    for z0 in range(0, shape[0], chunk):
        for y0 in range(0, shape[1], chunk):
            for x0 in range(0, shape[2], chunk):
                block = tuple(min(chunk, shape[k] - lo) for k, lo in enumerate((z0, y0, x0)))
                d = distance_block((z0, y0, x0), block, centres, radii)
                v = 100 + 2 * d + noise.normal(0, 3, block).astype(np.float32)
                a[z0:z0 + block[0], y0:y0 + block[1], x0:x0 + block[2]] = np.clip(np.rint(v), 0, 255).astype("u1")
        print(f"{path}: {min(z0 + chunk, shape[0])}/{shape[0]} slices", file=sys.stderr)


def write_4d(path, frames, side, seed, sigma=3.0):
    rng = np.random.default_rng(seed)
    start, radii = spheres(rng, 3, (side,) * 3, 40, 80)
    end, _ = spheres(rng, 3, (side,) * 3, 40, 80)
    noise = np.random.default_rng(seed + 1)
    a = zarr.open(path, mode="w", shape=(frames, side, side, side), chunks=(1, side, side, side), dtype="<f4")
    for t in range(frames):
        s = t / max(1, frames - 1)
        centres = (1 - s) * start + s * end
        d = distance_block((0, 0, 0), (side,) * 3, centres, radii)
        a[t] = 100 + 2 * d + (noise.normal(0, sigma, d.shape).astype(np.float32) if sigma > 0 else 0)
        print(f"{path}: frame {t + 1}/{frames}", file=sys.stderr)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    names = sys.argv[2:] or ["spheres2g", "spheres4d", "spheres4d-smooth", "small"]
    os.makedirs(out, exist_ok=True)
    for name in names:
        path = os.path.join(out, name + ".zarr")
        if os.path.exists(os.path.join(path, ".zarray")):
            continue
        if name == "spheres2g":
            write_3d(path, (1024, 1024, 2048), 256, 6, 60, 220, 7)
        elif name == "spheres4d":
            write_4d(path, 64, 256, 8)
        elif name == "spheres4d-smooth":
            write_4d(path, 64, 256, 8, sigma=0)
        elif name == "small":
            write_3d(path, (512, 256, 256), 64, 6, 8, 28, 9)
        else:
            sys.exit(f"unknown volume {name}")


if __name__ == "__main__":
    main()
