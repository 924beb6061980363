"""What the volume tests (nifti_test.py, zarr_test.py) share: an attached
NRRD file's samples and spacing read with numpy, the reference they compare
ariso's readers against (independent of ariso's own NRRD reader), and
`ariso info` of a bad file measured as a user meets it."""
import gzip
import subprocess
import time

import numpy as np

NRRD_TYPES = {"uint8": "u1", "uchar": "u1", "int8": "i1", "signed char": "i1", "uint16": "u2", "ushort": "u2",
              "unsigned short": "u2", "int16": "i2", "short": "i2", "uint32": "u4", "int32": "i4", "int": "i4",
              "float": "f4", "double": "f8"}


def read_nrrd(path):
    """(samples as a Fortran-ordered array, x fastest; spacing) of an attached NRRD."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"\n\n")
    fields = {}
    for line in data[:end].decode().splitlines()[1:]:
        if line.startswith("#") or ": " not in line:
            continue
        key, value = line.split(": ", 1)
        fields[key.strip()] = value.strip()
    sizes = [int(s) for s in fields["sizes"].split()]
    body = data[end + 2:]
    if fields.get("encoding") in ("gzip", "gz"):
        body = gzip.decompress(body)
    order = ">" if fields.get("endian") == "big" else "<"
    dtype = np.dtype(order + NRRD_TYPES[fields["type"]])
    samples = np.frombuffer(body, dtype=dtype, count=int(np.prod(sizes))).reshape(sizes, order="F")
    spacing = [1.0] * len(sizes)
    if "spacings" in fields:
        spacing = [float(s) if s != "nan" else 1.0 for s in fields["spacings"].split()]
    elif "space directions" in fields:
        vectors = fields["space directions"].replace("none", "").split(")")
        lengths = [float(np.linalg.norm([float(c) for c in v.strip(" (").split(",")])) for v in vectors if "(" in v]
        spacing[:len(lengths)] = lengths
    return samples.astype(dtype.newbyteorder("=")), spacing


def expect_refused(test, ariso, path, *needles):
    """`ariso info PATH` of a bad file under /usr/bin/time, checked on `test`
    (a unittest.TestCase): it fails, naming the file and each needle, without
    a crash and within 200 MiB resident. Returns (message, seconds)."""
    start = time.monotonic()
    r = subprocess.run(["/usr/bin/time", "-f", "maxrss %M", ariso, "info", path], capture_output=True, text=True)
    seconds = time.monotonic() - start
    message, rss_kib = r.stderr, int(r.stderr.rsplit("maxrss ", 1)[1])
    test.assertNotEqual(r.returncode, 0, path)
    test.assertIn(path, message)
    for needle in needles:
        test.assertIn(needle, message)
    test.assertNotIn("Segmentation", message)
    test.assertLess(rss_kib, 200 * 1024, f"{path}: {rss_kib} KiB resident for a bad file")
    return message, seconds
