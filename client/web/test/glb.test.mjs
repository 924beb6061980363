// .glb files of `ariso extract` and `ariso-client` read by readers that are
// not ours: the Khronos glTF validator, and three.js's GLTFLoader with
// Google's Draco decoder (draco3d, the library three's DRACOLoader wraps).
// Each has the triangle count and bounds of the .ply of the same request,
// and a NIfTI volume's affine is the node's matrix.
import { after, test } from "node:test";
import assert from "node:assert/strict";
import { execFile } from "node:child_process";
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";
import { promisify } from "node:util";

import createDecoderModule from "draco3d/draco_decoder_nodejs.js";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import validator from "gltf-validator";

import { CLIENT, SHARED, root, startServer } from "./processes.mjs";

const ARISO = process.env.ARISO_CLI ?? path.join(root, "build/release/core/ariso");
const run = (command, args) => promisify(execFile)(command, args, { maxBuffer: 1 << 28 });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "ariso-glb-"));
after(() => fs.rmSync(tmp, { recursive: true, force: true }));

// The triangle count and bounds of one of our binary little-endian .ply files.
function readPly(file) {
  const bytes = fs.readFileSync(file);
  const end = bytes.indexOf("end_header\n") + "end_header\n".length;
  const header = bytes.subarray(0, end).toString();
  const vertices = Number(header.match(/element vertex (\d+)/)[1]);
  const faces = Number(header.match(/element face (\d+)/)[1]);
  const floats = (header.match(/property float/g) ?? []).length;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < vertices; ++v) {
    for (let a = 0; a < 3; ++a) {
      const x = bytes.readFloatLE(end + 4 * (v * floats + a));
      lo[a] = Math.min(lo[a], x);
      hi[a] = Math.max(hi[a], x);
    }
  }
  return { triangles: faces, lo, hi };
}

// A DRACOLoader stand-in for GLTFLoader in Node (three's own needs Web
// Workers): decodes with draco3d into a BufferGeometry, as DRACOLoader does.
async function dracoLoader() {
  const draco = await createDecoderModule({});
  return {
    preload() {},
    decodeDracoFile(buffer, onLoad, attributeIds, attributeTypes, colorSpace, onError) {
      try {
        const decoder = new draco.Decoder();
        const mesh = new draco.Mesh();
        const status = decoder.DecodeArrayToMesh(new Int8Array(buffer), buffer.byteLength, mesh);
        if (!status.ok()) throw new Error(`Draco: ${status.error_msg()}`);
        const geometry = new THREE.BufferGeometry();
        for (const [name, id] of Object.entries(attributeIds)) {
          const attribute = decoder.GetAttributeByUniqueId(mesh, id);
          const n = mesh.num_points() * attribute.num_components();
          const ptr = draco._malloc(n * 4);
          decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, draco.DT_FLOAT32, n * 4, ptr);
          geometry.setAttribute(name, new THREE.BufferAttribute(new Float32Array(draco.HEAPF32.buffer, ptr, n).slice(),
                                                                 attribute.num_components()));
          draco._free(ptr);
        }
        const n = mesh.num_faces() * 3;
        const ptr = draco._malloc(n * 4);
        decoder.GetTrianglesUInt32Array(mesh, n * 4, ptr);
        geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(draco.HEAPU32.buffer, ptr, n).slice(), 1));
        draco._free(ptr);
        draco.destroy(mesh);
        draco.destroy(decoder);
        onLoad(geometry);
      } catch (e) {
        onError(e);
      }
    },
  };
}

// The validator's report (errors listed) and three's scene of a .glb.
async function readGlb(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes);
  const loader = new GLTFLoader();
  loader.setDRACOLoader(await dracoLoader());
  const gltf = await loader.parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), "");
  let triangles = 0;
  let node = null;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    node = o;
    triangles += o.geometry.index.count / 3;
    const p = o.geometry.attributes.position;
    for (let i = 0; i < p.count; ++i) {
      for (let a = 0; a < 3; ++a) {
        lo[a] = Math.min(lo[a], p.getComponent(i, a));
        hi[a] = Math.max(hi[a], p.getComponent(i, a));
      }
    }
  });
  return { report, triangles, lo, hi, node, normals: node?.geometry.attributes.normal !== undefined };
}

function assertSameMesh(glb, ply, what) {
  assert.equal(glb.report.issues.numErrors, 0, `${what}: ${JSON.stringify(glb.report.issues.messages)}`);
  assert.equal(glb.triangles, ply.triangles, what);
  const extent = Math.max(...[0, 1, 2].map((a) => ply.hi[a] - ply.lo[a]));
  for (let a = 0; a < 3; ++a) {  // Draco's 14-bit quantization moves points by < 3 steps
    assert.ok(Math.abs(glb.lo[a] - ply.lo[a]) <= extent * 2e-4, `${what}: lo[${a}] ${glb.lo[a]} vs ${ply.lo[a]}`);
    assert.ok(Math.abs(glb.hi[a] - ply.hi[a]) <= extent * 2e-4, `${what}: hi[${a}] ${glb.hi[a]} vs ${ply.hi[a]}`);
  }
}

test("ariso extract: Draco and plain .glb match the .ply of the same request", async () => {
  const volume = path.join(SHARED, "data/ct_head_headsq.nrrd");
  const args = ["extract", volume, "--iso", "1000", "--band", "800:1200", "--normals"];
  await run(ARISO, [...args, "--out", path.join(tmp, "head.ply")]);
  await run(ARISO, [...args, "--out", path.join(tmp, "head.glb")]);
  await run(ARISO, [...args, "--out", path.join(tmp, "plain.glb"), "--glb-plain"]);
  const ply = readPly(path.join(tmp, "head.ply"));
  assert.ok(ply.triangles > 10000, `${ply.triangles} triangles`);
  const draco = await readGlb(path.join(tmp, "head.glb"));
  assertSameMesh(draco, ply, "Draco .glb");
  assert.ok(draco.normals, "normals asked for");
  assert.ok(draco.report.info.extensionsUsed.includes("KHR_draco_mesh_compression"));
  const plain = await readGlb(path.join(tmp, "plain.glb"));
  assertSameMesh(plain, ply, "plain .glb");
  assert.deepEqual(plain.lo, ply.lo, "plain positions are the .ply's floats");
  assert.ok(fs.statSync(path.join(tmp, "head.glb")).size * 4 < fs.statSync(path.join(tmp, "plain.glb")).size);
});

test("an empty isosurface gives a valid .glb without a mesh", async () => {
  await run(ARISO, ["extract", "synth:sphere", "--iso", "100", "--out", path.join(tmp, "empty.glb")]);
  const empty = await readGlb(path.join(tmp, "empty.glb"));
  assert.equal(empty.report.issues.numErrors, 0, JSON.stringify(empty.report.issues.messages));
  assert.equal(empty.triangles, 0);
});

test("a NIfTI volume's affine is the node's matrix", async () => {
  // A NIfTI file with a rotated, flipped affine, written from a NRRD by
  // nibabel (python3-nibabel).
  const nii = path.join(tmp, "rotated.nii.gz");
  await run("/usr/bin/python3", ["-c", `
import gzip, numpy as np, nibabel as nib, sys
raw = open(sys.argv[1], "rb").read()
end = raw.index(b"\\n\\n")
data = np.frombuffer(gzip.decompress(raw[end + 2:]), "<i2").reshape((64, 64, 93), order="F")
c, s = np.cos(0.4), np.sin(0.4)
affine = np.array([[-c * 0.8, s * 0.8, 0, 30], [s * 0.8, c * 0.8, 0, -12], [0, 0, 1.5, 4], [0, 0, 0, 1]])
nib.save(nib.Nifti1Image(data, affine), sys.argv[2])`, path.join(SHARED, "data/ct_head_headsq.nrrd"), nii]);
  const info = JSON.parse((await run(ARISO, ["info", "--json", nii])).stdout);
  await run(ARISO, ["extract", nii, "--iso", "1000", "--out", path.join(tmp, "rotated.glb")]);
  const glb = await readGlb(path.join(tmp, "rotated.glb"));
  assert.equal(glb.report.issues.numErrors, 0, JSON.stringify(glb.report.issues.messages));
  // The node maps a grid-frame point (origin + spacing * index) to the
  // affine's world position of that index.
  const m = glb.node.matrixWorld;
  for (const index of [[0, 0, 0], [10, 20, 30], [63, 1, 92]]) {
    const p = new THREE.Vector3(...index.map((i, a) => info.origin[a] + info.spacing[a] * i)).applyMatrix4(m);
    const w = info.index_to_world;
    const expected = [0, 1, 2].map((r) => w[4 * r] * index[0] + w[4 * r + 1] * index[1] + w[4 * r + 2] * index[2] + w[4 * r + 3]);
    for (let a = 0; a < 3; ++a) assert.ok(Math.abs(p.getComponent(a) - expected[a]) < 1e-6, `${index}: ${p.toArray()} vs ${expected}`);
  }
  // ariso-client: the same through a server whose catalog holds the file.
  const catalog = path.join(tmp, "catalog.toml");
  fs.writeFileSync(catalog, `[[volume]]\nid = "rotated"\npath = "${nii}"\n`);
  const server = await startServer(["--catalog", catalog]);
  try {
    await client(server.address, ["extract", "rotated", "--iso", "1000", "--out", path.join(tmp, "served.glb")]);
    await client(server.address, ["extract", "rotated", "--iso", "1000", "--out", path.join(tmp, "served.ply")]);
    const served = await readGlb(path.join(tmp, "served.glb"));
    assertSameMesh(served, readPly(path.join(tmp, "served.ply")), "ariso-client .glb");
    const a = served.node.matrix.toArray(), b = glb.node.matrix.toArray();
    for (let i = 0; i < 16; ++i) assert.ok(Math.abs(a[i] - b[i]) < 1e-9, `matrix ${a} vs ${b}`);
  } finally {
    await server.stop();
  }
});

async function client(address, args) {
  return run(CLIENT, ["--server", address, ...args]);
}
