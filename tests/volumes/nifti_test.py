#!/usr/bin/python3
"""NIfTI in ariso against an independent writer: nibabel (python3-nibabel).

Real volumes of ../shared/data are read here from their NRRD files (a small
reader of our own, below), written by nibabel as NIfTI-1 and NIfTI-2, one and
two files, gzipped or not, little- and big-endian, with scl_slope/scl_inter
and rotated affines, then read back by `ariso info --json` and `ariso
convert` (to NRRD): the same samples, spacing, origin and affine. Bad files
get a clear error naming the file, without allocating what a lying header
claims.

  nifti_test.py ARISO SHARED_DIR
"""
import gzip
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import nibabel as nib
import numpy as np

from volume_test_util import expect_refused, read_nrrd

ARISO = SHARED = None


def ariso(*args, check=True):
    r = subprocess.run([ARISO, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"ariso {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def info(path):
    return json.loads(ariso("info", "--json", path).stdout)


def samples_of(path, tmp):
    out = os.path.join(tmp, "back.nrrd")
    ariso("convert", path, out)
    return read_nrrd(out)[0]


class RoundTrips(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ariso-nifti-")
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.tmp, name)

    def check(self, path, samples, spacing, affine):
        got = info(path)
        self.assertEqual(got["grid"], list(samples.shape))
        np.testing.assert_allclose(got["spacing"][:3], np.abs(spacing[:3]), rtol=1e-6)
        np.testing.assert_allclose(got["index_to_world"], affine[:3].reshape(-1), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(got["origin"][:3], affine[:3, 3], rtol=1e-6, atol=1e-6)
        back = samples_of(path, self.tmp)
        self.assertEqual(back.dtype, samples.dtype, path)
        np.testing.assert_array_equal(back, samples, path)

    def test_real_volumes_in_every_layout(self):
        for name in ("ct_head_headsq", "walnut_ct", "hydrogen", "mri_t1_chris", "fmri4d_nibabel_example4d"):
            samples, spacing = read_nrrd(os.path.join(SHARED, "data", name + ".nrrd"))
            affine = np.diag([spacing[0], spacing[1], spacing[2], 1.0])
            affine[:3, 3] = [-12.5, 40.0, 3.25]
            for kind, file in ((nib.Nifti1Image, "one.nii.gz"), (nib.Nifti1Image, "one.nii"),
                               (nib.Nifti2Image, "two.nii"), (nib.Nifti2Image, "two.nii.gz"),
                               (nib.Nifti1Pair, "pair.img"), (nib.Nifti1Pair, "pair.img.gz")):
                with self.subTest(volume=name, file=file):
                    image = kind(samples, affine)
                    if samples.ndim == 4:
                        image.header.set_xyzt_units("mm", "sec")
                        image.header["pixdim"][4] = 2.5
                    nib.save(image, self.path(file))
                    self.check(self.path(file), samples, spacing, affine)
                    if samples.ndim == 4:
                        got = info(self.path(file))
                        self.assertEqual(got["dimension"], 4)
                        self.assertAlmostEqual(got["spacing"][3], 2.5)
            # Big-endian samples (and header).
            with self.subTest(volume=name, file="big-endian"):
                header = nib.Nifti1Header(endianness=">")
                header.set_data_dtype(samples.dtype)
                image = nib.Nifti1Image(samples, affine, header)
                nib.save(image, self.path("big.nii"))
                with open(self.path("big.nii"), "rb") as f:
                    self.assertEqual(f.read(4), (348).to_bytes(4, "big"))
                self.check(self.path("big.nii"), samples, spacing, affine)

    def test_rotated_affine_is_kept_and_origin_is_voxel_zero(self):
        samples, _ = read_nrrd(os.path.join(SHARED, "data", "nucleon.nrrd"))
        c, s = np.cos(0.3), np.sin(0.3)
        affine = np.array([[-0.9 * c, 0.9 * s, 0, 20], [0.9 * s, 0.9 * c, 0, -5], [0, 0, 1.2, 7], [0, 0, 0, 1]])
        for code in ("sform", "qform"):
            image = nib.Nifti1Image(samples, affine)
            image.header.set_sform(affine if code == "sform" else None, code=1 if code == "sform" else 0)
            image.header.set_qform(affine if code == "qform" else None, code=1 if code == "qform" else 0)
            nib.save(image, self.path(code + ".nii"))
            got = info(self.path(code + ".nii"))
            expected = nib.load(self.path(code + ".nii")).header.get_best_affine()
            np.testing.assert_allclose(got["index_to_world"], expected[:3].reshape(-1), atol=1e-5)
            np.testing.assert_allclose(got["spacing"], [0.9, 0.9, 1.2], rtol=1e-5)
            np.testing.assert_allclose(got["origin"], [20, -5, 7], atol=1e-5)

    def test_no_sform_or_qform_means_no_affine(self):
        samples, _ = read_nrrd(os.path.join(SHARED, "data", "nucleon.nrrd"))
        image = nib.Nifti1Image(samples, None)
        image.header.set_zooms((2.0, 2.0, 2.0))
        nib.save(image, self.path("plain.nii"))
        header = nib.load(self.path("plain.nii")).header
        self.assertEqual((int(header["sform_code"]), int(header["qform_code"])), (0, 0))
        got = info(self.path("plain.nii"))
        self.assertNotIn("index_to_world", got)
        self.assertEqual(got["origin"], [0, 0, 0])
        self.assertEqual(got["spacing"], [2, 2, 2])

    def test_scl_slope_and_inter_apply(self):
        samples, spacing = read_nrrd(os.path.join(SHARED, "data", "ct_head_headsq.nrrd"))
        for stored, slope, inter, out in (("i2", 0.5, -1024.0, "float32"), ("u1", 2.0, 1.0, "float32"),
                                          ("i4", 0.25, 3.0, "float64"), ("f8", 1.5, -2.0, "float64")):
            with self.subTest(stored=stored):
                data = np.clip(samples, np.iinfo(stored).min if stored[0] in "iu" else -1e9,
                               np.iinfo(stored).max if stored[0] in "iu" else 1e9).astype(stored)
                image = nib.Nifti1Image(data, np.diag(spacing + [1.0]))
                image.header.set_slope_inter(slope, inter)
                nib.save(image, self.path("scaled.nii.gz"))
                expected = nib.load(self.path("scaled.nii.gz")).get_fdata(dtype=np.float64)
                back = samples_of(self.path("scaled.nii.gz"), self.tmp)
                self.assertEqual(str(back.dtype), out)
                np.testing.assert_allclose(back, expected, rtol=1e-6 if out == "float32" else 1e-12)
        # slope 1, inter 0 (and slope 0: "no scaling") keep the stored type.
        for slope, inter in ((1.0, 0.0), (0.0, 5.0)):
            image = nib.Nifti1Image(samples, np.eye(4))
            nib.save(image, self.path("unscaled.nii"))
            with open(self.path("unscaled.nii"), "r+b") as f:
                f.seek(112)  # scl_slope, scl_inter
                f.write(np.array([slope, inter], "<f4").tobytes())
            self.assertEqual(info(self.path("unscaled.nii"))["type"], "int16")


class BadFiles(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ariso-nifti-bad-")
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)
        samples, _ = read_nrrd(os.path.join(SHARED, "data", "ct_head_headsq.nrrd"))
        self.good = os.path.join(self.tmp, "good.nii")
        nib.save(nib.Nifti1Image(samples, np.eye(4)), self.good)
        with open(self.good, "rb") as f:
            self.bytes = f.read()

    def refused(self, name, data, *needles):
        path = os.path.join(self.tmp, name)
        with (gzip.open(path, "wb") if name.endswith(".gz") else open(path, "wb")) as f:
            f.write(data)
        return expect_refused(self, ARISO, path, *needles)[0]

    def with_header(self, offset, values, dtype):
        data = bytearray(self.bytes)
        raw = np.array(values, dtype).tobytes()
        data[offset:offset + len(raw)] = raw
        return bytes(data)

    def test_truncated(self):
        self.refused("cut.nii", self.bytes[:len(self.bytes) // 2], "truncated: expected 761856 bytes of samples")
        self.refused("cut.nii.gz", self.bytes[:len(self.bytes) // 2], "truncated")
        self.refused("header-only.nii", self.bytes[:200], "not a NIfTI-1 or NIfTI-2 header")

    def test_lying_sizes_cost_no_allocation(self):
        # dim = [3, 30000, 30000, 30000]: 54 TB of int16 claimed.
        huge = self.with_header(40, [3, 30000, 30000, 30000, 1, 1, 1, 1], "<i2")
        self.refused("huge.nii", huge, "need 54000000000000 bytes, more than the limit")
        self.refused("huge.nii.gz", huge)
        # 2 GB claimed, within ariso's limit: only what arrives is allocated.
        big = self.with_header(40, [3, 1024, 1024, 1024, 1, 1, 1, 1], "<i2")
        self.refused("big.nii.gz", big, "truncated")

    def test_unsupported_and_malformed(self):
        complex_type = self.with_header(70, [32, 64], "<i2")  # datatype COMPLEX64, bitpix 64
        self.refused("complex.nii", complex_type, "COMPLEX64", "not supported")
        five_d = self.with_header(40, [5, 64, 64, 93, 1, 2, 1, 1], "<i2")
        self.refused("5d.nii", five_d, "more than 4 dimensions")
        two_d = self.with_header(40, [2, 64, 64, 1, 1, 1, 1, 1], "<i2")
        self.refused("2d.nii", two_d, "2D image")
        self.refused("noise.nii", bytes(range(256)) * 4, "not a NIfTI-1 or NIfTI-2 header")
        self.refused("empty.nii", b"", "empty")
        bad_dim = self.with_header(40, [3, 0, 64, 93], "<i2")
        self.refused("dim0.nii", bad_dim, "malformed NIfTI header")

    def test_missing_image_of_a_pair(self):
        samples, _ = read_nrrd(os.path.join(SHARED, "data", "nucleon.nrrd"))
        pair = os.path.join(self.tmp, "pair.hdr")
        nib.save(nib.Nifti1Pair(samples, np.eye(4)), pair)
        os.remove(os.path.join(self.tmp, "pair.img"))
        r = ariso("info", pair, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("pair.img", r.stderr)


if __name__ == "__main__":
    ARISO, SHARED = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
