#!/usr/bin/python3
"""Volumes for the region-read tests (volume_source_test.cc), written by
writers independent of ariso: python3-zarr 2.13 (Zarr v2: blosc, zstd, gzip,
none; C and F order; chunk files removed, so they hold the fill value), a
sharded Zarr v3 array built here byte by byte (zstd inner chunks through
numcodecs, the shard index and its crc32c computed here; index at the end
and at the start, empty inner chunks, a missing shard), NRRD files written
with numpy (raw little and big endian, attached and detached with line and
byte skips, 4D, gzip), headerless raw files, and NIfTI by python3-nibabel.

Each volume's samples are also written as `NAME.expected`: x fastest, the
host's byte order, fill values where chunks are missing. manifest.json lists
them: {"name", "path", "kind" (zarr, nrrd, raw, nifti), "type", "dims"
(x fastest), "expected", and for raw files "big_endian", "header_bytes"}.

  region_volumes.py OUT_DIR
"""
import gzip
import json
import os
import sys

import nibabel
import numcodecs
import numpy as np
import zarr

TYPES = {"u1": "uint8", "i1": "int8", "u2": "uint16", "i2": "int16", "u4": "uint32", "i4": "int32",
         "f4": "float32", "f8": "float64"}
NRRD_TYPES = {"u1": "uint8", "i1": "int8", "u2": "ushort", "i2": "short", "u4": "uint", "i4": "int",
              "f4": "float", "f8": "double"}


def samples(shape_zyx, code, seed):
    """Random samples of C-order shape (.., z, y, x); floats include NaN and inf."""
    rng = np.random.default_rng(seed)
    if code[0] == "f":
        data = rng.normal(0, 100, size=shape_zyx).astype(code)
        flat = data.reshape(-1)
        flat[::97] = np.nan
        flat[5::211] = np.inf
        return data
    info = np.iinfo(np.dtype(code))
    return rng.integers(info.min, info.max, size=shape_zyx, endpoint=True, dtype=np.dtype(code))


def crc32c(data):
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (0x82F63B78 ^ (c >> 1)) if c & 1 else c >> 1
        table.append(c)
    c = 0xFFFFFFFF
    for b in data:
        c = table[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


class Writer:
    def __init__(self, out):
        self.out = out
        self.entries = []

    def add(self, name, path, kind, data_zyx, **extra):
        """`data_zyx`: the samples as the volume has them (C order, x last)."""
        expected = os.path.join(self.out, name + ".expected")
        native = data_zyx.astype(data_zyx.dtype.newbyteorder("="))
        native.tofile(expected)
        code = native.dtype.str[1:]
        self.entries.append(dict(name=name, path=path, kind=kind, type=TYPES[code],
                                 dims=list(reversed(data_zyx.shape)), expected=expected, **extra))

    # ------------------------------------------------------------ Zarr v2

    def zarr_v2(self, name, data, chunks, compressor, order="C", remove=(), fill=0):
        path = os.path.join(self.out, name + ".zarr")
        z = zarr.open(path, mode="w", shape=data.shape, chunks=chunks, dtype=data.dtype, order=order,
                      compressor=compressor, fill_value=fill)
        z[...] = data
        for key in remove:
            os.remove(os.path.join(path, key))
        self.add(name, path, "zarr", zarr.open(path, mode="r")[...])

    # -------------------------------------------------- Zarr v3, sharded

    def zarr_v3_sharded(self, name, data, shard, inner, index_at_end, empty=(), missing=()):
        """A v3 array in shards of `shard` with inner chunks of `inner`
        (zstd), little-endian samples; inner chunks in `empty` (index tuples
        over the whole array's inner-chunk grid) get the empty entry, shards
        in `missing` are not written. Fill value 0."""
        path = os.path.join(self.out, name + ".zarr")
        os.makedirs(path)
        n = data.ndim
        meta = {
            "zarr_format": 3, "node_type": "array", "shape": list(data.shape),
            "data_type": TYPES[data.dtype.str[1:]],
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(shard)}},
            "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
            "fill_value": 0,
            "codecs": [{"name": "sharding_indexed", "configuration": {
                "chunk_shape": list(inner),
                "codecs": [{"name": "bytes", "configuration": {"endian": "little"}},
                           {"name": "zstd", "configuration": {"level": 3, "checksum": False}}],
                "index_codecs": [{"name": "bytes", "configuration": {"endian": "little"}}, {"name": "crc32c"}],
                "index_location": "end" if index_at_end else "start"}}],
            "attributes": {}}
        with open(os.path.join(path, "zarr.json"), "w") as f:
            json.dump(meta, f)
        expected = data.copy()
        zstd = numcodecs.Zstd(level=3)
        per_shard = [s // i for s, i in zip(shard, inner)]
        entries = int(np.prod(per_shard))
        shards = [(d + s - 1) // s for d, s in zip(data.shape, shard)]
        for sidx in np.ndindex(*shards):
            lo = [i * s for i, s in zip(sidx, shard)]
            if tuple(sidx) in missing:
                expected[tuple(slice(l, l + s) for l, s in zip(lo, shard))] = 0
                continue
            index = np.full(2 * entries, 2**64 - 1, dtype="<u8")
            body = b""
            for e, iidx in enumerate(np.ndindex(*per_shard)):
                origin = [l + i * c for l, i, c in zip(lo, iidx, inner)]
                if any(o >= d for o, d in zip(origin, data.shape)):
                    continue
                box = tuple(slice(o, o + c) for o, c in zip(origin, inner))
                global_idx = tuple(o // c for o, c in zip(origin, inner))
                if global_idx in empty:
                    expected[box] = 0
                    continue
                chunk = np.zeros(inner, dtype=data.dtype)
                part = data[box]
                chunk[tuple(slice(0, s) for s in part.shape)] = part
                packed = zstd.encode(chunk.astype(data.dtype.newbyteorder("<")).tobytes())
                index[2 * e] = len(body)
                index[2 * e + 1] = len(packed)
                body += packed
            table = index.tobytes()
            table += crc32c(table).to_bytes(4, "little")
            if not index_at_end:
                # Offsets count from the start of the shard, after the index.
                for e in range(entries):
                    if index[2 * e] != 2**64 - 1:
                        index[2 * e] += len(table)
                table = index.tobytes()
                table += crc32c(table).to_bytes(4, "little")
            key = os.path.join(path, "c", *[str(i) for i in sidx])
            os.makedirs(os.path.dirname(key), exist_ok=True)
            with open(key, "wb") as f:
                f.write(body + table if index_at_end else table + body)
        self.add(name, path, "zarr", expected)

    # --------------------------------------------------------------- NRRD

    def nrrd(self, name, data, big_endian, detached=False, line_skip=0, byte_skip=0, encoding="raw"):
        dims = list(reversed(data.shape))
        order = ">" if big_endian else "<"
        body = data.astype(data.dtype.newbyteorder(order)).tobytes()
        if encoding == "gzip":
            body = gzip.compress(body)
        spacing = [0.5 + 0.25 * a for a in range(len(dims))]
        header = ["NRRD0004", f"type: {NRRD_TYPES[data.dtype.str[1:]]}", f"dimension: {len(dims)}",
                  "sizes: " + " ".join(map(str, dims)), "spacings: " + " ".join(map(str, spacing)),
                  "axis mins: " + " ".join(str(-3.0 + a) for a in range(len(dims))),
                  f"endian: {'big' if big_endian else 'little'}", f"encoding: {encoding}"]
        if line_skip:
            header.append(f"line skip: {line_skip}")
        if byte_skip:
            header.append(f"byte skip: {byte_skip}")
        prefix = b"".join(b"skipped line %d\n" % i for i in range(line_skip)) + b"S" * max(byte_skip, 0)
        path = os.path.join(self.out, name + (".nhdr" if detached else ".nrrd"))
        if detached:
            data_name = name + ".data"
            header.append(f"data file: {data_name}")
            with open(os.path.join(self.out, data_name), "wb") as f:
                f.write(prefix + body)
            text = "\n".join(header) + "\n"
            with open(path, "wb") as f:
                f.write(text.encode())
        else:
            with open(path, "wb") as f:
                f.write(("\n".join(header) + "\n\n").encode() + prefix + body)
        self.add(name, path, "nrrd", data)

    def raw(self, name, data, big_endian, header_bytes):
        path = os.path.join(self.out, name + ".raw")
        order = ">" if big_endian else "<"
        with open(path, "wb") as f:
            f.write(b"H" * header_bytes + data.astype(data.dtype.newbyteorder(order)).tobytes())
        self.add(name, path, "raw", data, big_endian=big_endian, header_bytes=header_bytes)

    def nifti(self, name, data):
        path = os.path.join(self.out, name + ".nii.gz")
        affine = np.array([[0.9, 0.1, 0, -10], [0, 1.1, 0.2, 5], [0, 0, 1.3, 2], [0, 0, 0, 1]])
        nibabel.save(nibabel.Nifti1Image(np.asfortranarray(data.T), affine), path)
        self.add(name, path, "nifti", data)


def main():
    out = sys.argv[1]
    w = Writer(out)
    zyx = (23, 17, 29)
    w.zarr_v2("v2-blosc-C", samples(zyx, "i2", 1), (8, 5, 7), numcodecs.Blosc(cname="lz4", shuffle=1),
              remove=["0.0.0", "2.3.4"], fill=-5)
    w.zarr_v2("v2-zstd-F", samples(zyx, "f4", 2), (7, 6, 8), numcodecs.Zstd(level=3), order="F",
              remove=["1.1.1"], fill=float("nan"))
    w.zarr_v2("v2-gzip-C", samples(zyx, "u2", 3).astype(">u2"), (9, 9, 9), numcodecs.GZip(level=5))
    w.zarr_v2("v2-none-F", samples(zyx, "u1", 4), (5, 17, 30), None, order="F", remove=["4.0.0"], fill=7)
    w.zarr_v2("v2-4d-zstd", samples((5, 9, 11, 13), "f8", 5), (2, 4, 5, 6), numcodecs.Zstd(level=1),
              remove=["1.0.1.1"])
    w.zarr_v3_sharded("v3-shard-end", samples(zyx, "i4", 6), (16, 8, 12), (4, 4, 6), True,
                      empty={(0, 0, 0), (3, 2, 1)}, missing={(1, 2, 2)})
    w.zarr_v3_sharded("v3-shard-start", samples(zyx, "f4", 7), (8, 10, 10), (4, 5, 5), False,
                      empty={(1, 1, 1)})
    w.nrrd("nrrd-little", samples(zyx, "i2", 8), False)
    w.nrrd("nrrd-big", samples(zyx, "f8", 9), True)
    w.nrrd("nrrd-big-detached", samples(zyx, "u4", 10), True, detached=True, line_skip=2, byte_skip=5)
    w.nrrd("nrrd-4d-little", samples((4, 9, 11, 13), "f4", 11), False, byte_skip=3)
    w.nrrd("nrrd-gzip", samples(zyx, "u2", 12), True, encoding="gzip")
    w.raw("raw-big", samples(zyx, "i2", 13), True, 0)
    w.raw("raw-little-header", samples((3, 6, 7, 8), "u2", 14), False, 100)
    w.nifti("nifti", samples(zyx, "i2", 15))
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump(w.entries, f, indent=1)


if __name__ == "__main__":
    main()
