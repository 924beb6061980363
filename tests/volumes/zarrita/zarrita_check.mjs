// zarrita (npm, an independent Zarr v3 implementation) for
// tests/volumes/zarrita_test.py:
//   node zarrita_check.mjs read STORE ARRAY OUT.bin      prints {"shape", "dtype"}; writes the samples
//                                                      (C order, little endian) to OUT.bin
//   node zarrita_check.mjs write IN.bin STORE SPEC.json  writes a v3 array at STORE (SPEC: shape,
//                                                      chunkShape, dtype, codecs, fillValue,
//                                                      chunkSeparator) holding IN.bin's samples
import { writeFileSync, readFileSync } from "node:fs";
import FileSystemStore from "@zarrita/storage/fs";
import * as zarr from "zarrita";

const kinds = {
  uint8: Uint8Array, int8: Int8Array, uint16: Uint16Array, int16: Int16Array,
  uint32: Uint32Array, int32: Int32Array, float32: Float32Array, float64: Float64Array,
};

const [command, ...args] = process.argv.slice(2);
if (command === "read") {
  const [store, path, out] = args;
  const array = await zarr.open.v3(zarr.root(new FileSystemStore(store)).resolve(path), { kind: "array" });
  const chunk = await zarr.get(array);
  const data = chunk.data;
  writeFileSync(out, Buffer.from(data.buffer, data.byteOffset, data.byteLength));
  console.log(JSON.stringify({ shape: array.shape, dtype: array.dtype, chunks: array.chunks }));
} else if (command === "write") {
  // zarrita's own gzip codec decodes only: numcodecs' GZip (the package
  // zarrita uses for zstd and blosc) encodes.
  zarr.registry.set("gzip", () => import("numcodecs/gzip").then((m) => m.default));
  const [input, store, specPath] = args;
  const spec = JSON.parse(readFileSync(specPath, "utf8"));
  const bytes = readFileSync(input);
  const Kind = kinds[spec.dtype];
  const copy = new Uint8Array(bytes.byteLength);
  copy.set(bytes);
  const data = new Kind(copy.buffer, 0, bytes.byteLength / Kind.BYTES_PER_ELEMENT);
  const array = await zarr.create(new FileSystemStore(store), spec);
  const stride = [];
  let step = 1;
  for (let a = spec.shape.length - 1; a >= 0; a--) {
    stride[a] = step;
    step *= spec.shape[a];
  }
  await zarr.set(array, null, { data, shape: spec.shape, stride });
} else {
  console.error("usage: zarrita_check.mjs read STORE ARRAY OUT.bin | write IN.bin STORE SPEC.json");
  process.exit(2);
}
