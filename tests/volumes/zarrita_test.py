#!/usr/bin/python3
"""Zarr v3 in ariso against an independent implementation: zarrita (npm,
pinned in tests/volumes/zarrita/package.json; `npm ci` there, as ./dev test
does).

- zarrita writes v3 arrays (real volumes of ../shared/data, and arrays of
  every sample type) with the bytes codec in both byte orders, transpose,
  gzip, zstd and blosc, "/" and "." chunk keys, partial edge chunks, missing
  chunks and fill values; `ariso info --json` and `ariso convert` to NRRD
  give the same samples.
- `ariso convert IN OUT.zarr` writes sharded v3 (OME-Zarr 0.5; zarrita reads
  shards but writes neither shards nor crc32c, so this direction is the
  check of our writer): zarrita reads the array back equal, for real 3D and
  4D volumes and every sample type.

  zarrita_test.py ARISO SHARED_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import zarr_test  # noqa: E402  (read_nrrd, the ariso helpers)

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "zarrita")
CHECK = os.path.join(HERE, "zarrita_check.mjs")
TYPES = ("uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64")


def node(*args):
    r = subprocess.run(["node", CHECK, *args], capture_output=True, text=True, cwd=HERE)
    if r.returncode != 0:
        raise AssertionError(f"zarrita {' '.join(args)} exited {r.returncode}: {r.stderr[-2000:]}")
    return r.stdout


def zarrita_write(store, data, chunks, codecs, fill=None, separator="/"):
    """A v3 array at `store` written by zarrita from the C-order array `data`."""
    raw = store + ".bin"
    np.ascontiguousarray(data).astype(data.dtype.newbyteorder("<")).tofile(raw)
    spec = {"shape": list(data.shape), "chunkShape": list(chunks), "dtype": str(data.dtype), "codecs": codecs,
            "chunkSeparator": separator}
    if fill is not None:
        spec["fillValue"] = fill
    with open(store + ".json", "w") as f:
        json.dump(spec, f)
    node("write", raw, store, store + ".json")


def zarrita_read(store, path):
    """(the array zarrita reads at `path` of `store`, its metadata)."""
    out = os.path.join(store + ".read.bin")
    meta = json.loads(node("read", store, path, out))
    data = np.fromfile(out, dtype=np.dtype(meta["dtype"]).newbyteorder("<")).reshape(meta["shape"])
    return data, meta


def bytes_codec(endian):
    return {"name": "bytes", "configuration": {"endian": endian}}


CODECS = {
    "bytes-little": [bytes_codec("little")],
    "bytes-big-gzip": [bytes_codec("big"), {"name": "gzip", "configuration": {"level": 5}}],
    "transpose-zstd": [{"name": "transpose", "configuration": {"order": [2, 0, 1]}}, bytes_codec("little"),
                       {"name": "zstd", "configuration": {"level": 3, "checksum": False}}],
    "transpose-big-blosc": [{"name": "transpose", "configuration": {"order": [1, 2, 0]}}, bytes_codec("big"),
                            {"name": "blosc", "configuration": {"cname": "lz4", "clevel": 5, "shuffle": "shuffle",
                                                                "typesize": 4, "blocksize": 0}}],
    "blosc-zstd-bitshuffle": [bytes_codec("little"),
                              {"name": "blosc", "configuration": {"cname": "zstd", "clevel": 3, "shuffle": "bitshuffle",
                                                                  "typesize": 2, "blocksize": 0}}],
}


class Zarrita(zarr_test.Base):
    @classmethod
    def setUpClass(cls):
        if not os.path.isdir(os.path.join(HERE, "node_modules", "zarrita")):
            raise AssertionError(f"zarrita is not installed: run `npm ci` in {HERE} (./dev test does)")

    def test_zarrita_v3_arrays_of_real_volumes(self):
        for name in ("neghip", "hydrogen", "ct_head_headsq", "walnut_ct"):
            samples, _ = zarr_test.real(name)
            data = zarr_test.zyx(samples)
            for cname, codecs in CODECS.items():
                for separator in ("/", "."):
                    if separator == "." and cname != "transpose-zstd":
                        continue
                    with self.subTest(volume=name, codecs=cname, separator=separator):
                        store = self.path(f"{name}.zarr")
                        zarrita_write(store, data, (17, 20, 23), codecs, separator=separator)
                        meta = zarr_test.load_json(os.path.join(store, "zarr.json"))
                        self.assertEqual(meta["codecs"][-1]["name"], codecs[-1]["name"])
                        self.check(store, samples, spacing=[1.0, 1.0, 1.0], origin=[0.0, 0.0, 0.0])

    def test_every_sample_type_both_ways(self):
        rng = np.random.default_rng(11)
        shape = (6, 7, 9)  # z, y, x
        for dtype in TYPES:
            t = np.dtype(dtype)
            if t.kind == "f":
                data = (rng.standard_normal(shape) * 1e3).astype(t)
            else:
                data = rng.integers(np.iinfo(t).min, np.iinfo(t).max, size=shape, endpoint=True, dtype=t)
            with self.subTest(dtype=dtype):
                store = self.path(f"{dtype}.zarr")
                zarrita_write(store, data, (4, 4, 4), CODECS["bytes-big-gzip"])
                self.check(store, data.T)
                # ariso's sharded v3 from it, read back by zarrita.
                out = self.path(f"{dtype}-ariso.zarr")
                zarr_test.ariso("convert", store, out)
                back, meta = zarrita_read(out, "/0")
                self.assertEqual(meta["dtype"], dtype)
                self.assertEqual(meta["shape"], list(shape))
                np.testing.assert_array_equal(back, data)

    def test_missing_chunks_and_fill_values(self):
        samples, _ = zarr_test.real("nucleon")
        data = zarr_test.zyx(samples)
        for dtype, fill in (("uint8", 9), ("float32", "NaN"), ("int16", -4)):
            with self.subTest(dtype=dtype):
                store = self.path("holes.zarr")
                zarrita_write(store, data.astype(dtype), (16, 16, 16), CODECS["transpose-zstd"], fill=fill)
                for key in ("c/0/0/0", "c/2/1/2"):
                    os.remove(os.path.join(store, key))
                expected = data.astype(dtype)
                value = np.nan if fill == "NaN" else fill
                expected[:16, :16, :16] = value
                expected[32:, 16:32, 32:] = value
                got = self.check(store, expected.T)
                if fill == "NaN":
                    self.assertEqual(got["non_finite"], 16 ** 3 + 9 * 16 * 9)

    def test_ariso_sharded_output_reads_back_in_zarrita(self):
        for name in ("neghip", "hydrogen", "ct_head_headsq", "mri4d_asl_mpld", "fmri4d_nibabel_example4d"):
            with self.subTest(volume=name):
                samples, spacing = zarr_test.real(name)
                store = self.path(name + ".zarr")
                zarr_test.ariso("convert", os.path.join(zarr_test.SHARED, "data", name + ".nrrd"), store)
                meta = zarr_test.load_json(os.path.join(store, "0", "zarr.json"))
                self.assertEqual(meta["codecs"][0]["name"], "sharding_indexed")
                back, got = zarrita_read(store, "/0")
                self.assertEqual(got["shape"], list(reversed(samples.shape)))
                np.testing.assert_array_equal(back, zarr_test.zyx(samples))
                group = zarr_test.load_json(os.path.join(store, "zarr.json"))
                scale = group["attributes"]["ome"]["multiscales"][0]["datasets"][0]["coordinateTransformations"][0]
                np.testing.assert_allclose(scale["scale"][-3:], list(reversed(spacing[:3])), rtol=1e-6)
        # Inner chunks of 16 in shards of 3x3x3, gzip.
        samples, _ = zarr_test.real("hydrogen")
        store = self.path("gzip.zarr")
        zarr_test.ariso("convert", os.path.join(zarr_test.SHARED, "data", "hydrogen.nrrd"), store, "--zarr-chunk", "16",
                        "--zarr-shard", "3", "--zarr-codec", "gzip")
        back, got = zarrita_read(store, "/0")
        self.assertEqual(got["chunks"], [16, 16, 16])
        np.testing.assert_array_equal(back, zarr_test.zyx(samples))


if __name__ == "__main__":
    zarr_test.ARISO, zarr_test.SHARED = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
