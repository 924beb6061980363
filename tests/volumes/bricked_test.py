#!/usr/bin/python3
"""Bricked extraction of volumes read by region (docs/bricks.md), against
files written by independent writers: a 256 MiB uint8 Zarr v2 store written
chunk by chunk by Debian's python3-zarr 2.13 and the same samples as a raw
NRRD written by numpy (memory-mapped by ariso).

- `ariso extract STORE --brick 128` never holds the volume: its peak RSS
  (/usr/bin/time's maximum resident set) stays below half the volume's bytes
  (not asserted for an AddressSanitizer build, whose quarantine keeps freed
  memory resident);
- the mesh has the unbricked mesh's components and Euler characteristic and
  no crack, and its .ply (read back by VTK's vtkPLYReader) has the triangles
  the stats say;
- the Zarr store and the mapped NRRD give the same .ply, byte for byte, and
  a 4D store (t, z, y, x) meshes in 4D bricks with the unbricked topology;
- without --stats the mesh is written brick by brick (mesh_parts.h), never
  held: the same bytes as the held mesh's file (.ply, .obj, .vtk, .tet),
  within the same memory bound, and no spool file left beside it.

  bricked_test.py ARISO
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import zarr

ARISO = None


def sanitized(binary):
    """An AddressSanitizer build: its quarantine keeps freed memory resident,
    so peak RSS says nothing about what the bricks hold (the release build's
    run asserts the bounds)."""
    r = subprocess.run(["ldd", binary], capture_output=True, text=True)
    return "libasan" in r.stdout


def spheres_field(shape, seed):
    """100 + 2 * distance to the nearest of four spheres, float32 (z, y, x);
    radii 20-60 on a field whose shortest axis is 128, in proportion on others."""
    rng = np.random.default_rng(seed)
    z, y, x = (np.arange(n, dtype=np.float32) for n in shape)
    d = np.full(shape, np.inf, dtype=np.float32)
    for _ in range(4):
        c = [rng.uniform(0.2 * n, 0.8 * n) for n in shape]
        r = np.float32(rng.uniform(20, 60) * min(shape) / 128)  # as large as the volume allows
        dist = np.sqrt((z - c[0])[:, None, None] ** 2 + (y - c[1])[None, :, None] ** 2 +
                       (x - c[2])[None, None, :] ** 2) - r
        np.minimum(d, dist, out=d)
    return 100 + 2 * d


def run(*args):
    r = subprocess.run(["/usr/bin/time", "-f", "%M", ARISO, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"ariso {' '.join(args)} exited {r.returncode}: {r.stderr}")
    peak_kb = int(r.stderr.strip().splitlines()[-1])
    return r, peak_kb * 1024


def stats_of(path):
    with open(path) as f:
        return json.load(f)


def vtk_triangles(ply):
    script = ("import sys\nfrom vtkmodules.vtkIOPLY import vtkPLYReader\n"
              "r = vtkPLYReader(); r.SetFileName(sys.argv[1]); r.Update()\n"
              "print(r.GetOutput().GetNumberOfPolys())\n")
    r = subprocess.run(["/usr/bin/python3", "-c", script, ply], capture_output=True, text=True, check=True)
    return int(r.stdout)


class Bricked(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="ariso-bricked-")
        # 512 x 512 x 1024 uint8 (x fastest): 256 MiB, written 64 slices at a
        # time; an eighth of it under AddressSanitizer (no memory bound there).
        cls.shape = (512, 256, 256) if sanitized(ARISO) else (1024, 512, 512)
        cls.store = os.path.join(cls.dir, "big.zarr")
        cls.nrrd = os.path.join(cls.dir, "big.nrrd")
        a = zarr.open(cls.store, mode="w", shape=cls.shape, chunks=(128, 128, 128), dtype="u1")
        with open(cls.nrrd, "wb") as f:
            z, y, x = cls.shape
            f.write(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: %d %d %d\nencoding: raw\n\n" % (x, y, z))
            field = None
            for z0 in range(0, cls.shape[0], 64):
                if field is None:
                    field = spheres_field((cls.shape[0] // 4, cls.shape[1] // 4, cls.shape[2] // 4), 3)
                # The field at quarter resolution, repeated 4x per axis (smooth, cheap to make).
                part = np.repeat(np.repeat(np.repeat(field[z0 // 4:(z0 + 64) // 4], 4, 0), 4, 1), 4, 2)
                block = np.clip(np.rint(part), 0, 255).astype("u1")
                a[z0:z0 + 64] = block
                f.write(block.tobytes())
        cls.volume_bytes = int(np.prod(cls.shape))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def extract(self, volume, name, *extra, iso="140.5", ext=".ply"):
        out = os.path.join(self.dir, name + ext)
        stats = os.path.join(self.dir, name + ".json")
        _, peak = run("extract", volume, "--iso", iso, "--out", out, "--stats", stats, *extra)
        return out, stats_of(stats), peak

    def assert_written_in_parts_alike(self, held, volume, *extra, iso="140.5"):
        """The run without --stats (the mesh written brick by brick) writes
        the bytes of `held` (a run with --stats, which holds the mesh);
        returns its peak RSS."""
        base, ext = os.path.splitext(held)
        parts = base + "-parts" + ext
        r, peak = run("extract", volume, "--iso", iso, "--out", parts, *extra)
        with open(held, "rb") as a, open(parts, "rb") as b:
            self.assertTrue(a.read() == b.read(), f"{parts}: not the bytes of the held mesh's file")
        self.assertEqual([f for f in os.listdir(self.dir) if f.endswith(".spool")], [], "a spool file was left")
        return peak

    def test_bricks_keep_memory_below_the_volume_and_the_topology(self):
        ply, s, peak = self.extract(self.store, "zarr128", "--brick", "128", "--threads", "2")
        self.assertEqual(s["bricks"]["brick"], 128)
        self.assertGreater(s["bricks"]["bricks"], 8)
        if not sanitized(ARISO):
            self.assertGreater(s["bricks"]["skipped"], 0)
            self.assertLess(peak, self.volume_bytes // 2, "the bricked run held the volume")
        whole_ply, whole, whole_peak = self.extract(self.store, "zarr0", "--brick", "0")
        self.assertGreater(whole_peak, self.volume_bytes, "the unbricked run reads the volume whole")
        t, w = s["topology"], whole["topology"]
        self.assertEqual((t["components"], t["euler"]), (w["components"], w["euler"]))
        self.assertEqual(t["boundary_edges"], 0)
        self.assertEqual(t["nonmanifold_edges"], 0)
        self.assertGreater(s["triangles"], 500 if sanitized(ARISO) else 10000)
        self.assertGreater(s["bricks"]["seam_vertices"], 0)
        self.assertEqual(vtk_triangles(ply), s["triangles"])
        # The same samples memory-mapped from a raw NRRD: the same mesh.
        mapped_ply, mapped, mapped_peak = self.extract(self.nrrd, "nrrd128", "--brick", "128", "--threads", "2")
        if not sanitized(ARISO):
            self.assertLess(mapped_peak, self.volume_bytes // 2, "the mapped run kept the volume's pages")
        with open(ply, "rb") as a, open(mapped_ply, "rb") as b:
            self.assertTrue(a.read() == b.read(), "Zarr and mapped NRRD bricks gave different meshes")
        # Written brick by brick (the same path after the reading).
        peak = self.assert_written_in_parts_alike(ply, self.store, "--brick", "128", "--threads", "2")
        if not sanitized(ARISO):
            self.assertLess(peak, self.volume_bytes // 2, "the run written in parts held the volume")

    def test_a_4d_store_meshes_in_4d_bricks(self):
        # 8 frames of 48^3 float32, a sphere moving along x; (t, z, y, x) chunks of one frame.
        path = os.path.join(self.dir, "moving.zarr")
        a = zarr.open(path, mode="w", shape=(8, 48, 48, 48), chunks=(1, 24, 24, 24), dtype="<f4")
        z, y, x = np.meshgrid(*(np.arange(48, dtype=np.float32),) * 3, indexing="ij")
        for t in range(8):
            a[t] = 12 - np.sqrt((x - 14 - 2.5 * t) ** 2 + (y - 23.3) ** 2 + (z - 24.1) ** 2)
        tet, s, _ = self.extract(path, "moving8", "--brick", "8", iso="0.5", ext=".tet")
        _, w, _ = self.extract(path, "moving0", "--brick", "0", iso="0.5", ext=".tet")
        self.assert_written_in_parts_alike(tet, path, "--brick", "8", iso="0.5")
        vtk, _, _ = self.extract(path, "moving8v", "--brick", "8", iso="0.5", ext=".vtk")
        self.assert_written_in_parts_alike(vtk, path, "--brick", "8", iso="0.5")
        self.assertEqual(s["dimension"], 4)
        self.assertGreater(s["bricks"]["bricks"], 1)
        self.assertEqual((s["topology"]["components"], s["topology"]["euler"]),
                         (w["topology"]["components"], w["topology"]["euler"]))
        self.assertEqual(s["topology"]["boundary_faces"], 0)
        self.assertEqual(s["topology"]["nonmanifold_faces"], 0)

    def test_zarr_stores_are_bricked_by_default(self):
        # A small 3D store (bricks of 256 cubes unless told) and a 4D one (64).
        small = os.path.join(self.dir, "small.zarr")
        a = zarr.open(small, mode="w", shape=(40, 40, 40), chunks=(16, 16, 16), dtype="<f4")
        z, y, x = np.meshgrid(*(np.arange(40, dtype=np.float32),) * 3, indexing="ij")
        a[:] = 12 - np.sqrt((x - 19.3) ** 2 + (y - 20.6) ** 2 + (z - 18.2) ** 2)
        _, s, _ = self.extract(small, "default3", iso="0.5")
        self.assertEqual(s["bricks"]["brick"], 256)
        _, s, _ = self.extract(small, "brick8", "--brick", "8", iso="0.5")
        self.assertEqual(s["bricks"]["bricks"], 125)
        for ext in (".ply", ".obj", ".vtk"):
            held, _, _ = self.extract(small, "normals8", "--brick", "8", "--normals", iso="0.5", ext=ext)
            self.assert_written_in_parts_alike(held, small, "--brick", "8", "--normals", iso="0.5")
        # Where bricks cannot go, the default falls back to the whole volume.
        for extra in (["--full"], ["--min-component", "20"]):
            _, s, _ = self.extract(small, "whole", *extra, iso="0.5")
            self.assertNotIn("bricks", s, extra)
        moving = os.path.join(self.dir, "moving4.zarr")
        m = zarr.open(moving, mode="w", shape=(3, 24, 24, 24), chunks=(1, 24, 24, 24), dtype="<f4")
        z, y, x = np.meshgrid(*(np.arange(24, dtype=np.float32),) * 3, indexing="ij")
        for t in range(3):
            m[t] = 8 - np.sqrt((x - 10 - t) ** 2 + (y - 11.5) ** 2 + (z - 12.2) ** 2)
        _, s, _ = self.extract(moving, "default4", iso="0.5", ext=".tet")
        self.assertEqual(s["dimension"], 4)
        self.assertEqual(s["bricks"]["brick"], 64)

    def test_what_bricks_refuse(self):
        r = subprocess.run([ARISO, "extract", self.store, "--iso", "140.5", "--min-component", "20", "--brick", "64"],
                           capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("cleanup", r.stderr)
        r = subprocess.run([ARISO, "extract", self.store, "--iso", "140.5", "--brick", "12"],
                           capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("multiple of max box", r.stderr)


if __name__ == "__main__":
    ARISO = sys.argv[1]
    unittest.main(argv=sys.argv[:1])
