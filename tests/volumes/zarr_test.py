#!/usr/bin/python3
"""Zarr v2 and OME-Zarr in ariso against an independent writer: python3-zarr 2.13.

Real volumes of ../shared/data are read here from their NRRD files (the small
reader of nifti_test.py), written by zarr as v2 arrays with every compressor
(Blosc with each shuffle, Zstd, GZip, Zlib, none), C and F order, odd chunk
sizes (partial edge chunks), "." and "/" dimension separators, then read back
by `ariso info --json` and `ariso convert` (to NRRD): the same samples. Arrays
of every sample type in both byte orders, missing chunks (the fill value),
OME-Zarr groups with two levels and scale/translation, and 4D (t, c, z, y, x)
groups are checked the same way. Bad stores get a clear error naming the
array and the chunk, quickly and without allocating what a lying header
claims.

  zarr_test.py ARISO SHARED_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numcodecs
import numpy as np
import zarr

from volume_test_util import expect_refused, read_nrrd

ARISO = SHARED = None


def load_json(path):
    with open(path) as f:
        return json.load(f)


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def real(name):
    return read_nrrd(os.path.join(SHARED, "data", name + ".nrrd"))


def ariso(*args, check=True):
    r = subprocess.run([ARISO, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"ariso {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def info(path, *extra):
    return json.loads(ariso("info", "--json", path, *extra).stdout)


def zyx(samples):
    """The Zarr (C order, z y x) array of x-fastest samples of shape (X, Y, Z[, T])."""
    return np.ascontiguousarray(samples.T)


class Base(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ariso-zarr-")
        self.count = 0

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def path(self, name):
        self.count += 1
        return os.path.join(self.tmp, f"{self.count}-{name}")

    def back(self, store, *extra):
        out = self.path("back.nrrd")
        ariso("convert", store, out, *extra)
        return read_nrrd(out)[0]

    def check(self, store, samples, spacing=None, origin=None, *extra):
        got = info(store, *extra)
        self.assertEqual(got["grid"], list(samples.shape), store)
        self.assertEqual(got["dimension"], samples.ndim)
        self.assertEqual(got["type"], str(samples.dtype.newbyteorder("=")), store)
        finite = samples[np.isfinite(samples)] if samples.dtype.kind == "f" else samples
        if finite.size:
            self.assertAlmostEqual(got["min"], float(finite.min()), places=5)
            self.assertAlmostEqual(got["max"], float(finite.max()), places=5)
        if spacing is not None:
            np.testing.assert_allclose(got["spacing"], spacing, rtol=1e-9)
        if origin is not None:
            np.testing.assert_allclose(got["origin"], origin, rtol=1e-9, atol=1e-12)
        back = self.back(store, *extra)
        self.assertEqual(back.dtype, samples.dtype.newbyteorder("="), store)
        np.testing.assert_array_equal(back, samples, store)
        return got


COMPRESSORS = {
    "none": None,
    "blosc-lz4-shuffle": numcodecs.Blosc(cname="lz4", clevel=5, shuffle=numcodecs.Blosc.SHUFFLE),
    "blosc-zstd-bitshuffle": numcodecs.Blosc(cname="zstd", clevel=3, shuffle=numcodecs.Blosc.BITSHUFFLE),
    "blosc-blosclz-noshuffle": numcodecs.Blosc(cname="blosclz", clevel=9, shuffle=numcodecs.Blosc.NOSHUFFLE),
    "blosc-zlib-autoshuffle": numcodecs.Blosc(cname="zlib", clevel=4, shuffle=numcodecs.Blosc.AUTOSHUFFLE),
    "zstd": numcodecs.Zstd(level=3),
    "gzip": numcodecs.GZip(level=5),
    "zlib": numcodecs.Zlib(level=6),
}


class RoundTrips(Base):
    def test_real_volumes_every_compressor_and_order(self):
        for name in ("neghip", "nucleon", "hydrogen", "ct_head_headsq", "fmri4d_nibabel_example4d"):
            samples, _ = real(name)
            data = zyx(samples)
            chunks = (1,) * (data.ndim - 3) + (17, 20, 23)
            for cname, compressor in COMPRESSORS.items():
                for order in ("C", "F"):
                    with self.subTest(volume=name, compressor=cname, order=order):
                        store = self.path(f"{name}.zarr")
                        z = zarr.open(store, mode="w", shape=data.shape, chunks=chunks, dtype=data.dtype,
                                      compressor=compressor, order=order)
                        z[...] = data
                        self.assertEqual(load_json(os.path.join(store, ".zarray"))["order"], order)
                        self.check(store, samples, spacing=[1.0] * samples.ndim)

    def test_every_sample_type_in_both_byte_orders(self):
        rng = np.random.default_rng(7)
        shape = (5, 6, 7)  # z, y, x
        for code in ("|u1", "|i1", "<u2", ">u2", "<i2", ">i2", "<u4", ">u4", "<i4", ">i4", "<f4", ">f4", "<f8", ">f8"):
            dtype = np.dtype(code)
            if dtype.kind == "f":
                data = (rng.standard_normal(shape) * 1000).astype(dtype)
            else:
                info_ = np.iinfo(dtype)
                data = rng.integers(info_.min, info_.max, size=shape, endpoint=True, dtype=dtype.newbyteorder("="))
                data = data.astype(dtype)
            for cname in ("none", "blosc-lz4-shuffle", "zstd", "gzip"):
                with self.subTest(dtype=code, compressor=cname):
                    store = self.path("typed.zarr")
                    z = zarr.open(store, mode="w", shape=shape, chunks=(2, 3, 4), dtype=dtype,
                                  compressor=COMPRESSORS[cname])
                    z[...] = data
                    self.assertEqual(load_json(os.path.join(store, ".zarray"))["dtype"], code)
                    self.check(store, data.T.astype(dtype.newbyteorder("=")))

    def test_missing_chunks_hold_the_fill_value(self):
        samples, _ = real("nucleon")
        data = zyx(samples)
        for dtype, fill in (("u1", 7), ("f4", "nan"), ("i2", -5), ("f8", -2.5)):
            with self.subTest(dtype=dtype, fill=fill):
                store = self.path("holes.zarr")
                fill_value = float("nan") if fill == "nan" else fill
                z = zarr.open(store, mode="w", shape=data.shape, chunks=(16, 16, 16), dtype=dtype,
                              fill_value=fill_value, compressor=COMPRESSORS["zstd"])
                z[...] = data.astype(dtype)
                removed = ["0.0.0", "1.2.0", "2.2.2"]
                for key in removed:
                    os.remove(os.path.join(store, key))
                expected = zarr.open(store, mode="r")[...]  # zarr's own reading of the holes
                self.assertTrue(np.all(np.isnan(expected[:16, :16, :16])) if fill == "nan"
                                else np.all(expected[:16, :16, :16] == fill))
                meta = load_json(os.path.join(store, ".zarray"))
                self.assertEqual(meta["fill_value"], "NaN" if fill == "nan" else fill)
                got = self.check(store, expected.T)
                if fill == "nan":
                    # 16x16x16 + 16x9x16 + 9x9x9 (the last chunks of 41 hold 9).
                    self.assertEqual(got["non_finite"], 4096 + 2304 + 729)

    def test_all_chunks_missing_and_null_fill(self):
        store = self.path("empty.zarr")
        zarr.open(store, mode="w", shape=(4, 5, 6), chunks=(2, 2, 2), dtype="i4", fill_value=None)
        meta = load_json(os.path.join(store, ".zarray"))
        self.assertIsNone(meta["fill_value"])
        got = self.check(store, np.zeros((6, 5, 4), "i4"))
        self.assertEqual((got["min"], got["max"]), (0, 0))

    def test_nested_dimension_separator(self):
        samples, _ = real("hydrogen")
        data = zyx(samples)
        store = self.path("nested.zarr")
        z = zarr.open(store, mode="w", shape=data.shape, chunks=(20, 30, 64), dtype=data.dtype,
                      compressor=COMPRESSORS["gzip"], dimension_separator="/")
        z[...] = data
        self.assertTrue(os.path.isfile(os.path.join(store, "1", "0", "0")))
        self.check(store, samples)
        self.check(os.path.join(store, ".zarray"), samples)  # the metadata file stands for the folder

    def test_leading_axes_of_size_one_are_dropped(self):
        samples, _ = real("nucleon")
        data = zyx(samples)[None, None]
        store = self.path("5d.zarr")
        z = zarr.open(store, mode="w", shape=data.shape, chunks=(1, 1, 16, 16, 16), dtype=data.dtype)
        z[...] = data
        self.check(store, samples)

    def test_ome_zarr_two_levels_with_scale_and_translation(self):
        samples, _ = real("neghip")
        full = zyx(samples)
        half = np.ascontiguousarray(full[::2, ::2, ::2])
        group = self.path("ome.zarr")
        root = zarr.open_group(group, mode="w")
        for level, data in (("0", full), ("1", half)):
            a = root.create_dataset(level, shape=data.shape, chunks=(16, 16, 16), dtype=data.dtype,
                                    compressor=COMPRESSORS["blosc-lz4-shuffle"])
            a[...] = data
        # z, y, x scale and translation per level; the multiscale's own scale after them.
        root.attrs["multiscales"] = [{
            "version": "0.4", "name": "neghip",
            "axes": [{"name": "z", "type": "space", "unit": "micrometer"},
                     {"name": "y", "type": "space", "unit": "micrometer"},
                     {"name": "x", "type": "space", "unit": "micrometer"}],
            "datasets": [
                {"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1.5, 0.8, 0.5]},
                                                            {"type": "translation", "translation": [10, 20, 30]}]},
                {"path": "1", "coordinateTransformations": [{"type": "scale", "scale": [3.0, 1.6, 1.0]},
                                                            {"type": "translation", "translation": [10.75, 20.4, 30.25]}]},
            ],
            "coordinateTransformations": [{"type": "scale", "scale": [2.0, 1.0, 1.0]}],
        }]
        self.assertTrue(os.path.isfile(os.path.join(group, ".zgroup")))
        self.check(group, samples, spacing=[0.5, 0.8, 3.0], origin=[30, 20, 20])
        self.check(group, half.T, [1.0, 1.6, 6.0], [30.25, 20.4, 21.5], "--level", "1")
        r = ariso("info", group, "--level", "2", check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("level 2 does not exist; the group has 2 levels", r.stderr)
        # ariso extract takes the group and its level too.
        mesh = self.path("mesh.ply")
        ariso("extract", group, "--level", "1", "--iso", "64", "--out", mesh)
        self.assertGreater(os.path.getsize(mesh), 1000)

    def test_ome_zarr_4d_t_c_z_y_x(self):
        samples, spacing = real("fmri4d_nibabel_example4d")
        data = zyx(samples)[:, None]  # t, c=1, z, y, x
        group = self.path("4d.ome.zarr")
        root = zarr.open_group(group, mode="w")
        a = root.create_dataset("0", shape=data.shape, chunks=(1, 1, 12, 48, 64), dtype=data.dtype,
                                compressor=COMPRESSORS["zstd"])
        a[...] = data
        root.attrs["multiscales"] = [{
            "version": "0.4",
            "axes": [{"name": "t", "type": "time", "unit": "second"}, {"name": "c", "type": "channel"},
                     {"name": "z", "type": "space"}, {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
            "datasets": [{"path": "0", "coordinateTransformations": [
                {"type": "scale", "scale": [2.5, 1.0, 2.2, 2.0, 2.0]},
                {"type": "translation", "translation": [0.5, 0.0, -3.0, 4.0, 5.0]}]}],
        }]
        got = self.check(group, samples, spacing=[2.0, 2.0, 2.2, 2.5], origin=[5.0, 4.0, -3.0, 0.5])
        self.assertEqual(got["dimension"], 4)
        # Several channels are refused.
        two = self.path("2c.ome.zarr")
        root = zarr.open_group(two, mode="w")
        root.create_dataset("0", shape=(2, 3, 4, 5), chunks=(1, 3, 4, 5), dtype="u1")
        root.attrs["multiscales"] = [{"version": "0.4", "axes": [
            {"name": "c", "type": "channel"}, {"name": "z", "type": "space"}, {"name": "y", "type": "space"},
            {"name": "x", "type": "space"}], "datasets": [{"path": "0"}]}]
        r = ariso("info", two, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("has 2 channels", r.stderr)

    def test_sharded_v3_written_by_ariso_reads_back(self):
        # ariso's own writer (sharded Zarr v3, OME-Zarr 0.5); python3-zarr 2.13 cannot read v3.
        for name in ("neghip", "hydrogen", "fmri4d_nibabel_example4d"):
            with self.subTest(volume=name):
                samples, spacing = real(name)
                store = self.path(name + ".zarr")
                ariso("convert", os.path.join(SHARED, "data", name + ".nrrd"), store)
                meta = load_json(os.path.join(store, "0", "zarr.json"))
                self.assertEqual(meta["codecs"][0]["name"], "sharding_indexed")
                got = self.check(store, samples)
                np.testing.assert_allclose(got["spacing"][:3], spacing[:3], rtol=1e-6)
        # Other chunks, shards and the gzip inner codec.
        samples, _ = real("neghip")
        store = self.path("gzip.zarr")
        ariso("convert", os.path.join(SHARED, "data", "neghip.nrrd"), store, "--zarr-chunk", "16", "--zarr-shard", "3",
              "--zarr-codec", "gzip")
        meta = load_json(os.path.join(store, "0", "zarr.json"))
        self.assertEqual(meta["chunk_grid"]["configuration"]["chunk_shape"], [48, 48, 48])
        sharding = meta["codecs"][0]["configuration"]
        self.assertEqual(sharding["chunk_shape"], [16, 16, 16])
        self.assertEqual(sharding["codecs"][1]["name"], "gzip")
        self.check(store, samples)


class BadStores(Base):
    def setUp(self):
        super().setUp()
        samples, _ = real("nucleon")
        self.data = zyx(samples)

    def store(self, compressor="zstd", **kw):
        store = self.path("bad.zarr")
        z = zarr.open(store, mode="w", shape=self.data.shape, chunks=(16, 16, 16), dtype=self.data.dtype,
                      compressor=COMPRESSORS[compressor], **kw)
        z[...] = self.data
        return store

    def edit_meta(self, store, **changes):
        path = os.path.join(store, ".zarray")
        meta = load_json(path)
        meta.update(changes)
        with open(path, "w") as f:
            json.dump(meta, f)

    def refused(self, store, *needles):
        message, seconds = expect_refused(self, ARISO, store, *needles)
        self.assertNotIn("terminate", message)
        self.assertLess(seconds, 10, f"{store}: {seconds:.1f} s for a bad store")
        return message

    def write_chunk(self, store, key, data):
        with open(os.path.join(store, key), "wb") as f:
            f.write(data)

    def test_metadata_that_is_not_json_or_missing(self):
        store = self.store()
        with open(os.path.join(store, ".zarray"), "w") as f:
            f.write('{"zarr_format": 2, "shape": [41, 41')
        self.refused(store, "is not JSON")
        with open(os.path.join(store, ".zarray"), "w") as f:
            f.write("[1, 2, 3]")
        self.refused(store, "expected a JSON object")
        store = self.store()
        self.edit_meta(store, shape="41x41x41")
        self.refused(store, "shape must be a list of integers")
        # A group whose level names an array that is not there.
        group = self.path("ome.zarr")
        zarr.open_group(group, mode="w").attrs["multiscales"] = [{"version": "0.4", "datasets": [{"path": "0"}],
                                                                   "axes": ["z", "y", "x"]}]
        self.refused(group, "names the array '0', which is not there")
        # A plain group.
        group = self.path("plain.zarr")
        zarr.open_group(group, mode="w")
        self.refused(group, "without OME-Zarr multiscales")

    def test_truncated_and_corrupt_chunks(self):
        for compressor in ("zstd", "gzip", "blosc-lz4-shuffle", "zlib"):
            with self.subTest(compressor=compressor):
                store = self.store(compressor)
                chunk = os.path.join(store, "1.1.1")
                data = read_bytes(chunk)
                with open(chunk, "wb") as f:
                    f.write(data[:len(data) // 2])
                self.refused(store, "chunk '1.1.1'")
                store = self.store(compressor)
                chunk = os.path.join(store, "0.1.2")
                data = bytearray(read_bytes(chunk))
                for i in range(len(data) // 3, len(data) - 8):
                    data[i] ^= 0x5A
                with open(chunk, "wb") as f:
                    f.write(bytes(data))
                message = self.refused(store, "chunk '0.1.2'")
                self.assertTrue(any(w in message for w in ("corrupt", "truncated", "decodes to", "decode to more than", "hold")), message)

    def test_wrong_decoded_size(self):
        store = self.store("none")
        self.write_chunk(store, "0.0.1", b"\x01" * 1000)
        self.refused(store, "chunk '0.0.1'", "decodes to 1000 bytes, expected 4096")
        store = self.store("zstd")
        self.write_chunk(store, "2.0.0", numcodecs.Zstd().encode(b"\x02" * 5000))
        self.refused(store, "chunk '2.0.0'", "more than 4096 bytes")
        store = self.store("gzip")
        self.write_chunk(store, "2.0.0", numcodecs.GZip().encode(b"\x02" * 100))
        self.refused(store, "chunk '2.0.0'", "decodes to 100 bytes, expected 4096")
        store = self.store("blosc-lz4-shuffle")
        self.write_chunk(store, "2.0.0", numcodecs.Blosc().encode(b"\x02" * 100))
        self.refused(store, "chunk '2.0.0'", "blosc data hold 100 bytes, expected 4096")
        # A chunk whose shape claims 512 MiB but whose data hold 100 bytes costs
        # what it holds (refused within the 200 MB resident bound of refused()).
        store = self.store("gzip")
        self.edit_meta(store, chunks=[512, 1024, 1024])
        self.write_chunk(store, "0.0.0", numcodecs.GZip().encode(b"\x02" * 100))
        self.refused(store, "chunk '0.0.0'", "decodes to 100 bytes, expected 536870912")
        store = self.store("zstd")
        self.edit_meta(store, chunks=[512, 1024, 1024])
        self.write_chunk(store, "0.0.0", numcodecs.Zstd().encode(b"\x02" * 100))
        self.refused(store, "chunk '0.0.0'", "decodes to 100 bytes, expected 536870912")
        # A chunk file far larger than a chunk can need is not read.
        store = self.store("zstd")
        self.write_chunk(store, "0.0.0", b"\x00" * (3 << 20))
        self.refused(store, "chunk '0.0.0'", "more than a chunk of 4096 decoded bytes can need")

    def test_unknown_codecs_dtypes_filters_and_orders(self):
        store = self.store()
        self.edit_meta(store, compressor={"id": "lz4", "acceleration": 1})
        self.refused(store, "unknown compressor 'lz4'")
        for dtype in ("<i8", "<c8", "|b1", "<M8[ns]", [["a", "<f4"]]):
            with self.subTest(dtype=dtype):
                store = self.store()
                self.edit_meta(store, dtype=dtype)
                self.refused(store, "is not supported")
        store = self.store()
        self.edit_meta(store, filters=[{"id": "delta", "dtype": "<u1"}])
        self.refused(store, "filters", "not supported")
        store = self.store()
        self.edit_meta(store, order="K")
        self.refused(store, "order 'K'")

    def test_absurd_shapes_and_chunk_counts(self):
        store = self.store()
        self.edit_meta(store, shape=[10 ** 12] * 3)
        self.refused(store, "overflow")
        store = self.store()
        self.edit_meta(store, shape=[10 ** 6, 10 ** 6, 10 ** 3])
        self.refused(store, "more than the limit")
        store = self.store()
        self.edit_meta(store, shape=[2000, 2000, 2000], chunks=[1, 1, 1])
        self.refused(store, "more than 67108864 chunks")
        store = self.store()
        self.edit_meta(store, chunks=[10 ** 6, 10 ** 6, 10 ** 6])
        self.refused(store, "larger than the limit")
        store = self.store()
        self.edit_meta(store, chunks=[0, 16, 16])
        self.refused(store, "has a size < 1")
        store = self.store()
        self.edit_meta(store, shape=[41, 41])
        self.refused(store, "different numbers of axes")
        # A 2D array (of 4 million missing chunks) is refused before a chunk is read.
        store = self.store()
        self.edit_meta(store, shape=[2000, 2000], chunks=[1, 1])
        self.refused(store, "an array of shape 2000x2000; ariso reads 3 axes")


if __name__ == "__main__":
    ARISO, SHARED = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
