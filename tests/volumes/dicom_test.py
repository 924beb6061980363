#!/usr/bin/python3
"""DICOM series in ariso against independent writers: pydicom (python3-pydicom)
writes synthetic CT series from the real volumes of ../shared/data, file
names shuffled; GDCM's own gdcmconv (libgdcm-tools) recompresses them. ariso
reads the folder (`ariso info --json`, `ariso convert` to NRRD): the same
Hounsfield samples, spacing, origin and patient-space affine. Bad series get
an error naming the folder or file and the problem; a slice on which GDCM
asserts (junk in a JPEG stream) ends GDCM's child process, not ariso, and a
server serves the other volumes of its catalog.

  dicom_test.py ARISO SHARED_DIR [ARISO_SERVER ARISO_CLIENT]
"""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

sys.path.insert(0, os.path.dirname(__file__))
from nifti_test import read_nrrd  # noqa: E402  (the tests' own small NRRD reader)

ARISO = SHARED = SERVER = CLIENT = None
CT_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.2"


def write_series(folder, hu, spacing, origin, row=(1, 0, 0), col=(0, 1, 0), series_uid=None, description="synthetic",
                 positions=None, shuffle=True, samples_per_pixel=1):
    """One CT slice file per z of `hu` (x, y, z) with intercept -1024, names shuffled."""
    os.makedirs(folder, exist_ok=True)
    series_uid = series_uid or generate_uid()
    study_uid = generate_uid()
    normal = np.cross(row, col)
    nz = hu.shape[2]
    names = [f"IM{n:05d}" for n in range(nz)]
    if shuffle:
        random.Random(7).shuffle(names)
    for k in range(nz):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CT_IMAGE_STORAGE
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
        ds.SOPClassUID = CT_IMAGE_STORAGE
        ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
        ds.StudyInstanceUID = study_uid
        ds.SeriesInstanceUID = series_uid
        ds.SeriesDescription = description
        ds.Modality = "CT"
        ds.PatientName = "Phantom^Test"
        ds.InstanceNumber = k + 1
        p = np.array(origin, float) + k * spacing[2] * normal if positions is None else positions[k]
        ds.ImagePositionPatient = [f"{v:.6f}" for v in p]
        ds.ImageOrientationPatient = [f"{v:.6f}" for v in (*row, *col)]
        ds.PixelSpacing = [f"{spacing[1]:g}", f"{spacing[0]:g}"]  # rows (y), columns (x)
        ds.Rows, ds.Columns = hu.shape[1], hu.shape[0]
        ds.SamplesPerPixel = samples_per_pixel
        ds.PhotometricInterpretation = "MONOCHROME2" if samples_per_pixel == 1 else "RGB"
        if samples_per_pixel > 1:
            ds.PlanarConfiguration = 0
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
        ds.RescaleIntercept, ds.RescaleSlope = "-1024", "1"
        stored = (hu[:, :, k].T.astype(np.int32) + 1024).astype("<u2")  # rows of x
        if samples_per_pixel > 1:
            stored = np.repeat(stored[:, :, None], samples_per_pixel, axis=2)
        ds.PixelData = stored.tobytes()
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.save_as(os.path.join(folder, names[k]), write_like_original=False)
    return series_uid, names


def ariso(*args):
    return subprocess.run([ARISO, *args], capture_output=True, text=True)


class Series(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        samples, spacing = read_nrrd(os.path.join(SHARED, "data", "ct_head_headsq.nrrd"))
        cls.hu = (samples.astype(np.int32) - 1024).astype(np.int16)  # as Hounsfield units
        cls.spacing = spacing
        cls.origin = (-102.4, -99.2, 37.5)

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ariso-dicom-")
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)

    def folder(self, name):
        return os.path.join(self.tmp, name)

    def read(self, folder, *args):
        r = ariso("info", "--json", folder, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        info = json.loads(r.stdout)
        out = os.path.join(self.tmp, "back.nrrd")
        r = ariso("convert", folder, out, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        return info, read_nrrd(out)[0]

    def refused(self, folder, *needles, args=()):
        r = ariso("info", folder, *args)
        self.assertNotEqual(r.returncode, 0, r.stdout)
        for needle in needles:
            self.assertIn(needle, r.stderr)
        return r.stderr

    def test_axial_series_with_shuffled_names(self):
        _, names = write_series(self.folder("ct"), self.hu, self.spacing, self.origin)
        self.assertNotEqual(sorted(names), names)  # name order is not slice order
        with open(os.path.join(self.folder("ct"), "README.txt"), "w") as f:
            f.write("not DICOM: skipped\n")
        info, back = self.read(self.folder("ct"))
        self.assertEqual(info["grid"], [64, 64, 93])
        self.assertEqual(info["type"], "int16")  # intercept -1024 on uint16: Hounsfield units
        np.testing.assert_allclose(info["spacing"], self.spacing, rtol=1e-6)
        np.testing.assert_allclose(info["origin"], self.origin, atol=1e-5)
        np.testing.assert_allclose(info["index_to_world"],
                                   [3.2, 0, 0, self.origin[0], 0, 3.2, 0, self.origin[1], 0, 0, 1.5, self.origin[2]],
                                   atol=1e-5)
        np.testing.assert_array_equal(back, self.hu)

    def test_oblique_series_sorted_along_its_normal(self):
        c, s = np.cos(0.5), np.sin(0.5)
        row, col = (c, s, 0.0), (0.0, 0.0, -1.0)  # a tilted coronal stack: the normal is not +z
        write_series(self.folder("oblique"), self.hu, self.spacing, self.origin, row=row, col=col)
        info, back = self.read(self.folder("oblique"))
        normal = np.cross(row, col)
        expected = np.zeros((3, 4))
        expected[:, 0], expected[:, 1], expected[:, 2] = 3.2 * np.array(row), 3.2 * np.array(col), 1.5 * normal
        expected[:, 3] = self.origin
        np.testing.assert_allclose(info["index_to_world"], expected.reshape(-1), atol=1e-5)
        np.testing.assert_array_equal(back, self.hu)

    def test_compressed_transfer_syntaxes(self):
        write_series(self.folder("ct"), self.hu, self.spacing, self.origin)
        for flag, name in (("--jpegls", "JPEG-LS"), ("--j2k", "JPEG 2000"), ("--rle", "RLE"), ("--jpeg", "JPEG")):
            with self.subTest(name):
                out = self.folder(flag.strip("-"))
                os.makedirs(out)
                for f in os.listdir(self.folder("ct")):
                    r = subprocess.run(["gdcmconv", flag, os.path.join(self.folder("ct"), f), os.path.join(out, f)],
                                       capture_output=True, text=True)
                    self.assertEqual(r.returncode, 0, r.stderr)
                _, back = self.read(out)
                np.testing.assert_array_equal(back, self.hu)

    def test_several_series_need_a_uid(self):
        uid_a, _ = write_series(self.folder("two"), self.hu, self.spacing, self.origin, description="bone")
        small = self.hu[:, :, :10]
        uid_b, names = write_series(self.folder("b"), small, self.spacing, self.origin, description="scout")
        for n in names:
            shutil.move(os.path.join(self.folder("b"), n), os.path.join(self.folder("two"), "B" + n))
        message = self.refused(self.folder("two"), "2 series", uid_a, uid_b, "93 file(s)", "10 file(s)", "\"scout\"")
        self.assertIn("--series", message)
        info, back = self.read(self.folder("two"), "--series", uid_b)
        self.assertEqual(info["grid"], [64, 64, 10])
        np.testing.assert_array_equal(back, small)
        self.refused(self.folder("two"), "no series 1.2.3", args=("--series", "1.2.3"))

    def test_bad_series(self):
        folder = self.folder("gap")
        _, names = write_series(folder, self.hu, self.spacing, self.origin, shuffle=False)
        os.remove(os.path.join(folder, names[40]))
        self.refused(folder, "unequal slice spacing", "3 mm from", "a missing slice")

        positions = [np.array(self.origin) + [0, 0, 1.5 * k] for k in range(93)]
        positions[50] = positions[49]
        write_series(self.folder("dup"), self.hu, self.spacing, self.origin, positions=positions)
        self.refused(self.folder("dup"), "at one position")

        tilted = [np.array(self.origin) + [0, 0.4 * k, 1.5 * k] for k in range(93)]
        write_series(self.folder("tilt"), self.hu, self.spacing, self.origin, positions=tilted)
        self.refused(self.folder("tilt"), "not perpendicular", "gantry")

        write_series(self.folder("rgb"), self.hu[:, :, :4], self.spacing, self.origin, samples_per_pixel=3)
        self.refused(self.folder("rgb"), "3 samples per pixel")

        folder = self.folder("cut")
        _, names = write_series(folder, self.hu[:, :, :8], self.spacing, self.origin, shuffle=False)
        path = os.path.join(folder, names[3])
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[:len(data) - 3000])
        message = self.refused(folder, names[3], "truncated")
        self.assertNotIn("Incomplete Pixel Data", message)  # GDCM's own warning stays quiet

        os.makedirs(self.folder("empty"))
        with open(os.path.join(self.folder("empty"), "notes.txt"), "w") as f:
            f.write("nothing here")
        self.refused(self.folder("empty"), "no DICOM file among its 1 files")
        self.refused(self.folder("missing"), "missing: cannot open: No such file")

        one = self.folder("one")
        write_series(one, self.hu[:, :, :1], self.spacing, self.origin)
        self.refused(one, "one slice, a 2D image")

    @unittest.skipIf(len(sys.argv) < 5, "needs ariso-server and ariso-client (service build)")
    def test_catalog_entry_points_at_a_folder(self):
        uid_a, _ = write_series(self.folder("two"), self.hu, self.spacing, self.origin, description="bone")
        uid_b, names = write_series(self.folder("b"), self.hu[:, :, :12], self.spacing, self.origin)
        for n in names:
            shutil.move(os.path.join(self.folder("b"), n), os.path.join(self.folder("two"), "B" + n))
        # A series that makes GDCM abort, and one whose slice is malformed:
        # each fails alone, the others are served.
        junk, damaged = self.jpeg_series_with_junk("junk")
        malformed = self.folder("malformed")
        _, names = write_series(malformed, self.hu[:, :, :3], self.spacing, self.origin, shuffle=False)
        with open(os.path.join(malformed, names[2]), "r+b") as f:
            f.seek(140)
            f.write(b"\xff" * 8)
        catalog = os.path.join(self.tmp, "catalog.toml")
        with open(catalog, "w") as f:
            f.write(f'[[volume]]\nid = "ct"\npath = "two"\nseries = "{uid_a}"\n'
                    f'[[volume]]\nid = "scout"\npath = "two"\nseries = "{uid_b}"\n'
                    f'[[volume]]\nid = "junk"\npath = "junk"\n'
                    f'[[volume]]\nid = "malformed"\npath = "malformed"\n')
        server = subprocess.Popen([SERVER, "--listen", "127.0.0.1:0", "--catalog", catalog, "--quiet"],
                                  stderr=subprocess.PIPE, text=True)
        try:
            address, log = None, []
            for line in server.stderr:
                log.append(line)
                if "listening on " in line:
                    address = line.split("listening on ")[1].split()[0]
                    break
            self.assertIsNotNone(address, "the server did not start: " + "".join(log))
            log = "".join(log)
            self.assertRegex(log, r"volume 'junk' failed to load: .*died of SIGABRT.*" + damaged)
            self.assertRegex(log, r"volume 'malformed' failed to load: .*" + names[2] + ": malformed DICOM")
            listed = subprocess.run([CLIENT, "--server", address, "list"], capture_output=True, text=True)
            self.assertEqual(listed.returncode, 0, listed.stderr)
            self.assertRegex(listed.stdout, r"ct\b.*64x64x93")
            self.assertRegex(listed.stdout, r"scout\b.*64x64x12")
        finally:
            server.terminate()
            server.wait()

    def jpeg_series_with_junk(self, name):
        """A JPEG series whose slice 1 has junk before its scan: libjpeg warns, and
        GDCM asserts on the warning (gdcmJPEGBITSCodec.hxx:386)."""
        from pydicom import dcmread
        from pydicom.encaps import encapsulate, generate_pixel_data_frame
        plain, folder = self.folder(name + "-plain"), self.folder(name)
        _, names = write_series(plain, self.hu[:, :, :3], self.spacing, self.origin, shuffle=False)
        os.makedirs(folder)
        for n in names:
            subprocess.run(["gdcmconv", "--jpeg", os.path.join(plain, n), os.path.join(folder, n)], check=True)
        path = os.path.join(folder, names[1])
        ds = dcmread(path)
        frame = next(generate_pixel_data_frame(ds.PixelData))
        scan = frame.find(b"\xff\xda")
        ds.PixelData = encapsulate([frame[:scan] + bytes(24) + frame[scan:]])
        ds.save_as(path, write_like_original=True)
        return folder, names[1]

    def test_a_reader_library_that_aborts_is_an_error(self):
        folder, damaged = self.jpeg_series_with_junk("junk")
        r = ariso("info", folder)
        self.assertEqual(r.returncode, 1, r.stderr)  # not 134: GDCM died in the reader's child
        for needle in ("the reader process died of SIGABRT", damaged, "Assertion"):
            self.assertIn(needle, r.stderr)

    def test_unsupported_transfer_syntax(self):
        folder = self.folder("mpeg")
        _, names = write_series(folder, self.hu[:, :, :3], self.spacing, self.origin, shuffle=False)
        from pydicom import dcmread
        path = os.path.join(folder, names[1])
        from pydicom.encaps import encapsulate
        ds = dcmread(path)
        ds.file_meta.TransferSyntaxUID = "1.2.840.10008.1.2.4.100"  # MPEG2 video
        ds.PixelData = encapsulate([bytes(64) * 64])
        ds["PixelData"].is_undefined_length = True
        ds.save_as(path, write_like_original=True)
        self.refused(folder, names[1])


if __name__ == "__main__":
    ARISO, SHARED = sys.argv[1], sys.argv[2]
    SERVER, CLIENT = (sys.argv[3], sys.argv[4]) if len(sys.argv) >= 5 else (None, None)
    unittest.main(argv=sys.argv[:1], verbosity=2)
