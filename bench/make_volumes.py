#!/usr/bin/python3
"""Large volumes for the memory benchmarks, made from the shared real scans
(never committed: they go where the caller says, e.g. build/bench-volumes/).

  ct112  the cranium CT upsampled 2x on each axis by linear interpolation
         (256x256x108 -> 511x511x215), mirrored along z to 430 slices, plus
         Gaussian noise of sigma 8 (numpy default_rng(5)); int16, 112M voxels.
  mri35  the T1 MRI (188x256x190) resampled by trilinear interpolation to
         301x370x316, plus Gaussian noise of sigma 3 (default_rng(6)),
         rounded and clipped to uint8; 35M voxels.

Each is written as a raw-encoded NRRD (no compression: they load fast).

  bench/make_volumes.py OUT_DIR [ct112] [mri35]     (default: both)
Needs Debian's python3-numpy and python3-scipy (/usr/bin/python3).
"""
import gzip
import os
import sys

import numpy as np


def read_nrrd(path):
    """The attached, gzip-encoded NRRDs of the shared data folder."""
    with open(path, "rb") as f:
        blob = f.read()
    head, _, body = blob.partition(b"\n\n")
    fields = {}
    for line in head.decode().splitlines()[1:]:
        if ":" in line and not line.startswith("#"):
            k, v = line.split(":", 1)
            fields[k.strip()] = v.strip()
    dtype = {"short": "<i2", "int16": "<i2", "unsigned char": "u1", "uchar": "u1", "uint8": "u1",
             "unsigned short": "<u2", "uint16": "<u2", "float": "<f4"}[fields["type"]]
    sizes = [int(s) for s in fields["sizes"].split()]
    data = gzip.decompress(body) if fields.get("encoding") == "gzip" else body
    # x fastest: numpy's C order is (z, y, x).
    return np.frombuffer(data, dtype=dtype).reshape(sizes[::-1]), fields


def write_nrrd(path, volume, type_name, spacing):
    z, y, x = volume.shape
    header = ("NRRD0004\ntype: %s\ndimension: 3\nsizes: %d %d %d\nspacings: %g %g %g\n"
              "endian: little\nencoding: raw\n\n") % (type_name, x, y, z, *spacing)
    with open(path + ".tmp", "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(volume).tobytes())
    os.replace(path + ".tmp", path)


def upsample2(a, axis):
    """2n - 1 samples: the old ones and the midpoints between them."""
    n = a.shape[axis]
    shape = list(a.shape)
    shape[axis] = 2 * n - 1
    out = np.empty(shape, dtype=np.float32)
    even = [slice(None)] * a.ndim
    even[axis] = slice(0, None, 2)
    odd = [slice(None)] * a.ndim
    odd[axis] = slice(1, None, 2)
    lo = [slice(None)] * a.ndim
    lo[axis] = slice(0, n - 1)
    hi = [slice(None)] * a.ndim
    hi[axis] = slice(1, n)
    out[tuple(even)] = a
    out[tuple(odd)] = 0.5 * (a[tuple(lo)].astype(np.float32) + a[tuple(hi)])
    return out


def ct112(shared, out):
    v, _ = read_nrrd(os.path.join(shared, "ct_head_cranium0051.nrrd"))
    f = v.astype(np.float32)
    for axis in range(3):
        f = upsample2(f, axis)
    f = np.concatenate([f, f[::-1]], axis=0)  # z is numpy's axis 0
    f += np.random.default_rng(5).normal(0.0, 8.0, f.shape).astype(np.float32)
    ct = np.clip(np.rint(f), -32768, 32767).astype("<i2")
    write_nrrd(os.path.join(out, "ct112.nrrd"), ct, "int16", (0.4785, 0.4785, 0.75))


def mri35(shared, out):
    from scipy.ndimage import zoom
    v, _ = read_nrrd(os.path.join(shared, "mri_t1_chris.nrrd"))
    target = (316, 370, 301)  # z, y, x
    f = zoom(v.astype(np.float32), [t / s for t, s in zip(target, v.shape)], order=1)
    f += np.random.default_rng(6).normal(0.0, 3.0, f.shape).astype(np.float32)
    mri = np.clip(np.rint(f), 0, 255).astype("u1")
    write_nrrd(os.path.join(out, "mri35.nrrd"), mri, "uint8", (0.55, 0.61, 0.6))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    which = sys.argv[2:] or ["ct112", "mri35"]
    here = os.path.dirname(os.path.abspath(__file__))
    shared = os.path.join(os.environ.get("ARISO_SHARED_DIR", os.path.join(here, "..", "..", "shared")), "data")
    os.makedirs(out, exist_ok=True)
    for name in which:
        path = os.path.join(out, name + ".nrrd")
        if os.path.exists(path):
            continue
        {"ct112": ct112, "mri35": mri35}[name](shared, out)
        print("made", path)


if __name__ == "__main__":
    main()
