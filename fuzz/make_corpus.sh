#!/usr/bin/env bash
# Writes the seed corpora of the fuzz targets (corpus/NAME/) with ariso's
# own writers: small valid inputs for every reader (nifti: nibabel's), next
# to the committed inputs that once found a bug (regression-*). Run from anywhere after
# a release build; the files are committed.
#   fuzz/make_corpus.sh [ARISO_CLI]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cli=${1:-$here/../build/release/core/ariso}
out=$here/corpus
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Inputs that found bugs (regression-*) stay; the rest is made again.
mkdir -p "$out"
find "$out" -type f ! -name 'regression-*' -delete
mkdir -p "$out"/{nrrd,raw,exr,tet,draco,catalog,request,nifti,dicom,zarr}

"$cli" synth torus --dims 6 --out "$out/nrrd/torus-gzip.nrrd"
"$cli" synth moving-spheres --dims 4,4,4,3 --out "$out/nrrd/spheres-4d.nrrd"
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 2\nencoding: raw\n\n\x00\x10\x20\x30\x40\x50\x60\x70' \
  > "$out/nrrd/raw-2x2x2.nrrd"
printf 'NRRD0004\ntype: int16\ndimension: 3\nsizes: 2 2 1\nendian: big\nencoding: raw\n\n\x00\x01\x00\x02\x00\x03\x00\x04' \
  > "$out/nrrd/int16-big.nrrd"
# raw: 6 layout bytes (dims 2,2,2; uint8; little endian; no header), then samples.
printf '\x01\x01\x01\x00\x00\x00\x00\x10\x20\x30\x40\x50\x60\x70' > "$out/raw/uint8-2x2x2"
printf '\x01\x01\x00\x06\x01\x02HH\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40\x00\x00\x80\x40' > "$out/raw/float32-big"
"$cli" convert "$out/nrrd/torus-gzip.nrrd" "$out/exr/torus.exr"
"$cli" convert "$out/nrrd/spheres-4d.nrrd" "$out/exr/spheres-4d.exr"
"$cli" extract synth:moving-spheres:6,6,6,4 --full --out "$out/tet/spheres.tet"
"$cli" extract synth:moving-spheres:6,6,6,4 --out "$out/tet/spheres-adaptive.tet"
"$cli" extract synth:torus:12 --out "$tmp/torus.drc"
"$cli" extract synth:torus:12 --normals --out "$tmp/torus-normals.drc"
for f in torus torus-normals; do
  { printf '\x00'; cat "$tmp/$f.drc"; } > "$out/draco/$f-one"
  { printf '\x01'; cat "$tmp/$f.drc"; } > "$out/draco/$f-two"
done
# nifti: written by nibabel (ariso has no NIfTI writer); byte 0 picks .nii (0) or .nii.gz (1).
/usr/bin/python3 - "$out/nifti" <<'PY'
import gzip, sys
import nibabel as nib, numpy as np
def save(name, image, gz):
    raw = image.to_bytes()
    with open(f"{sys.argv[1]}/{name}", "wb") as f:
        f.write(bytes([1 if gz else 0]) + (gzip.compress(raw, mtime=0) if gz else raw))
a = np.arange(24, dtype=np.int16).reshape((2, 3, 4), order="F")
affine = np.array([[-2.0, 0, 0, 10], [0, 3, 0, -20], [0, 0, 1.5, 5], [0, 0, 0, 1]])
save("int16-3d.nii", nib.Nifti1Image(a, affine), False)
scaled = nib.Nifti1Image(a.astype(np.uint8), affine)
scaled.header.set_slope_inter(0.5, -3)
save("uint8-scaled.nii.gz", scaled, True)
save("float32-4d-nifti2.nii", nib.Nifti2Image(np.linspace(0, 1, 48, dtype=np.float32).reshape((2, 3, 4, 2)), affine), False)
big = nib.Nifti1Header(endianness=">")
big.set_data_dtype(np.float64)
save("float64-big-endian.nii", nib.Nifti1Image(a.astype(np.float64), affine, big), False)
PY
# dicom: two consecutive slices of a 16x16x2 series written by pydicom, in
# each transfer syntax GDCM's gdcmconv writes; 4 bytes (little endian) give
# the first slice's length.
/usr/bin/python3 - "$tmp" <<'PY'
import sys
import numpy as np
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, ImplicitVRLittleEndian
series = "1.2.826.0.1.3680043.8.498.1"
for k in range(2):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = "1.2.840.10008.5.1.4.1.1.2"
    meta.MediaStorageSOPInstanceUID = f"1.2.826.0.1.3680043.8.498.2.{k}"
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
    ds.SOPClassUID, ds.SOPInstanceUID = meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID
    ds.SeriesInstanceUID, ds.SeriesDescription, ds.Modality = series, "fuzz", "CT"
    ds.ImagePositionPatient, ds.ImageOrientationPatient = [0, 0, 2.5 * k], [1, 0, 0, 0, 1, 0]
    ds.PixelSpacing, ds.Rows, ds.Columns = [0.5, 0.5], 16, 16
    ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 12, 11, 0
    ds.RescaleIntercept, ds.RescaleSlope = "-1024", "1"
    ds.PixelData = (np.arange(256, dtype="<u2").reshape(16, 16) * (k + 3)).tobytes()
    ds.is_little_endian, ds.is_implicit_VR = True, False
    ds.save_as(f"{sys.argv[1]}/explicit-{k}.dcm", write_like_original=False)
    ds.file_meta.TransferSyntaxUID = ImplicitVRLittleEndian
    ds.is_implicit_VR = True
    ds.save_as(f"{sys.argv[1]}/implicit-{k}.dcm", write_like_original=False)
PY
pair() {  # pair NAME FIRST SECOND
  { /usr/bin/python3 -c 'import os, struct, sys; sys.stdout.buffer.write(struct.pack("<I", os.path.getsize(sys.argv[1])))' "$2"
    cat "$2" "$3"; } > "$out/dicom/$1"
}
pair explicit "$tmp/explicit-0.dcm" "$tmp/explicit-1.dcm"
pair implicit "$tmp/implicit-0.dcm" "$tmp/implicit-1.dcm"
for flag in rle jpeg jpegls j2k; do
  for k in 0 1; do gdcmconv "--$flag" "$tmp/explicit-$k.dcm" "$tmp/$flag-$k.dcm"; done
  pair "$flag" "$tmp/$flag-0.dcm" "$tmp/$flag-1.dcm"
done

# zarr: whole stores packed as records (fuzz/zarr_fuzz.cc): byte 0 picks the
# level, then [key length: 1][key][value length: 3, little endian][value].
# python3-zarr's v2 arrays and an OME-Zarr v2 group, a v3 array made here
# (transpose, big endian, gzip), ariso's own sharded v3 output.
"$cli" convert synth:torus:6 "$tmp/torus.zarr"
"$cli" convert synth:moving-spheres:4,4,4,3 "$tmp/spheres-4d.zarr"
/usr/bin/python3 - "$tmp" "$out/zarr" <<'PY'
import gzip, json, os, sys
import numcodecs, numpy as np, zarr
tmp, out = sys.argv[1], sys.argv[2]
def pack(name, folder, level=0):
    records = bytearray([level])
    for root, _, files in os.walk(folder):
        for f in sorted(files):
            path = os.path.join(root, f)
            key = os.path.relpath(path, folder).encode()
            value = open(path, "rb").read()
            records += bytes([len(key)]) + key + len(value).to_bytes(3, "little") + value
    with open(os.path.join(out, name), "wb") as f:
        f.write(bytes(records))
a = (np.arange(120).reshape(4, 5, 6) * 37 % 251).astype("<i2")
for name, kw in (("v2-blosc-int16", dict(dtype="<i2", compressor=numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE))),
                 ("v2-zstd-f-float32", dict(dtype="<f4", compressor=numcodecs.Zstd(3), order="F", fill_value=float("nan"))),
                 ("v2-gzip-nested-uint16-big", dict(dtype=">u2", compressor=numcodecs.GZip(5), dimension_separator="/")),
                 ("v2-raw-int8", dict(dtype="|i1", compressor=None, fill_value=3))):
    store = os.path.join(tmp, name)
    z = zarr.open(store, mode="w", shape=a.shape, chunks=(2, 3, 4), **kw)
    z[...] = a.astype(kw["dtype"])
    if name.startswith("v2-zstd"):
        os.remove(os.path.join(store, "1.1.1"))
    pack(name, store)
group = os.path.join(tmp, "ome-v2")
root = zarr.open_group(group, mode="w")
root.create_dataset("0", data=a.astype("u1"), chunks=(2, 3, 4), compressor=numcodecs.Zstd(1))
root.create_dataset("1", data=a[::2, ::2, ::2].astype("u1"), chunks=(2, 2, 2), compressor=None)
root.attrs["multiscales"] = [{"version": "0.4", "axes": [{"name": n, "type": "space"} for n in "zyx"],
                              "datasets": [{"path": p, "coordinateTransformations": [
                                  {"type": "scale", "scale": [s, s, s]}, {"type": "translation", "translation": [1, 2, 3]}]}
                                  for p, s in (("0", 1.0), ("1", 2.0))]}]
pack("ome-v2-level0", group, 0)
pack("ome-v2-level1", group, 1)
v3 = os.path.join(tmp, "v3-transpose")
os.makedirs(os.path.join(v3, "c", "0", "0"), exist_ok=True)
json.dump({"zarr_format": 3, "node_type": "array", "shape": [3, 4, 5], "data_type": "float64",
           "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": [3, 4, 5]}},
           "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}}, "fill_value": "NaN",
           "codecs": [{"name": "transpose", "configuration": {"order": [2, 1, 0]}},
                      {"name": "bytes", "configuration": {"endian": "big"}}, {"name": "gzip", "configuration": {"level": 1}}]},
          open(os.path.join(v3, "zarr.json"), "w"))
with open(os.path.join(v3, "c", "0", "0", "0"), "wb") as f:
    f.write(gzip.compress(np.ascontiguousarray(np.arange(60.0).reshape(3, 4, 5).transpose(2, 1, 0)).astype(">f8").tobytes(), mtime=0))
pack("v3-transpose-big-gzip", v3)
pack("v3-sharded-torus", os.path.join(tmp, "torus.zarr"))
pack("v3-sharded-4d", os.path.join(tmp, "spheres-4d.zarr"))
PY

cp "$here/../deploy/catalog.example.toml" "$out/catalog/example.toml"
cat > "$out/catalog/raw.toml" <<'TOML'
[[volume]]
id = "ct.raw"
path = "ct.raw"
dims = [64, 64, 93]
type = "int16"
big_endian = true
header_bytes = 0
spacing = [1.0, 1.0, 2.0]
isovalue = 1150.5
description = "a raw volume"
TOML
proto=$here/../proto
encode() { protoc -I"$proto" --encode="ariso.v1.$1" ariso/v1/isosurface.proto > "$out/request/$2"; }
encode ExtractRequest extract-band <<< 'volume_id: "head" isovalue: 1150 band { lo: 1100 hi: 1200 } roi { lo: [1, 2, 3] hi: [5, 6, 7] } max_box: 16 draco_parts: 4'
encode ExtractRequest extract-4d <<< 'volume_id: "s" isovalue: 0.5 time: 1.5 draco_speed: 10 draco_position_bits: 11 normals: true analyze: true'
encode ExtractRequest extract-interval <<< 'volume_id: "head" interval_isovalues: [0.1, 0.4, 0.6] interval_boundary: true progress: true'
encode PrepareRequest prepare <<< 'volume_id: "head" isovalue: 1150 band { lo: 1100 hi: 1200 } min_component: 40 move_rule: MOVE_RULE_PAPER max_error: 0.5'
ls -R "$out" | grep -c . > /dev/null
echo "corpus: $(find "$out" -type f | wc -l) files in $out"
