// The viewer's side of the network: the Connect client of the page's
// gateway, an Extract answer streamed with its progress, its Draco parts
// decoded (in three's DRACOLoader workers) as each one's bytes are in and
// welded into one geometry (weld.ts), a mesh downloaded in one stream, and
// failures in words.
import * as THREE from "three";
import { DRACOLoader } from "three/examples/jsm/loaders/DRACOLoader.js";
import { create } from "@bufbuild/protobuf";
import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport } from "@connectrpc/connect-web";

import { ExtractRequestSchema, IsosurfaceService, type ExtractHeader } from "../gen/ariso/v1/isosurface_pb.js";
import { weldParts } from "./weld.js";

export const client = createClient(
  IsosurfaceService,
  createConnectTransport({ baseUrl: location.origin, useBinaryFormat: true }),
);

// A failed call as "Code: message".
export function errorText(e: unknown): string {
  const c = ConnectError.from(e);
  return `${Code[c.code] ?? c.code}: ${c.rawMessage}`;
}

const draco = new DRACOLoader();
draco.setDecoderPath("draco/");
function decodeDraco(bytes: Uint8Array): Promise<THREE.BufferGeometry> {
  return new Promise((resolve, reject) =>
    draco.parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer,
                (g) => resolve(g), (e) => reject(e)));
}

// The Draco parts of an answer, each decoded as soon as its bytes are in,
// while the later parts still arrive; then welded into one geometry.
class PartDecoder {
  private readonly bytes: Uint8Array;
  private readonly ends: number[];
  private readonly parts: Promise<THREE.BufferGeometry>[] = [];
  private have = 0;
  constructor(total: number, sizes: number[]) {
    this.bytes = new Uint8Array(total);
    let at = 0;
    this.ends = sizes.length > 0 ? sizes.map((n) => (at += n)) : [total];
  }
  add(chunk: Uint8Array) {
    if (this.have + chunk.length > this.bytes.length) throw new Error("more bytes than the header announced");
    this.bytes.set(chunk, this.have);
    this.have += chunk.length;
    while (this.parts.length < this.ends.length && this.ends[this.parts.length] <= this.have) {
      const k = this.parts.length;
      const part = decodeDraco(this.bytes.subarray(k === 0 ? 0 : this.ends[k - 1], this.ends[k]));
      part.catch(() => {});  // awaited in geometry(); an early failure is not unhandled
      this.parts.push(part);
    }
  }
  get received() { return this.have; }
  async geometry(): Promise<THREE.BufferGeometry> {
    if (this.have !== this.bytes.length) {
      throw new Error(`${this.have} of the ${this.bytes.length} bytes the header announced came`);
    }
    if (this.parts.length === 1) return this.parts[0];
    const parts = await Promise.all(this.parts);
    const mesh = weldParts(parts.map((g) => ({
      position: g.getAttribute("position").array as Float32Array,
      normal: g.getAttribute("normal")?.array as Float32Array | undefined,
      index: g.index!.array,
    })));
    for (const g of parts) g.dispose();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(mesh.position, 3));
    if (mesh.normal) geometry.setAttribute("normal", new THREE.BufferAttribute(mesh.normal, 3));
    geometry.setIndex(new THREE.BufferAttribute(mesh.index, 1));
    return geometry;
  }
}

// A streamed answer: its header, the bytes that came, when the header came
// (performance.now()), and its geometry (decoding parts still in flight; an
// empty geometry for an empty mesh).
export interface StreamedMesh {
  header: ExtractHeader;
  bytes: number;
  headerTime: number;
  geometry(): Promise<THREE.BufferGeometry>;
}

// Streams the mesh of `request` (an ExtractRequest init object), reporting
// the server's progress messages. Undefined when the stream ended without a
// header; throws what the call failed with (an abort included).
export async function streamMesh(request: object, signal: AbortSignal,
                                 progress: (fraction: number, stage: string) => void): Promise<StreamedMesh | undefined> {
  let header: ExtractHeader | undefined;
  let parts: PartDecoder | undefined;
  let headerTime = 0;
  for await (const m of client.extract(create(ExtractRequestSchema, request as never), { signal })) {
    if (m.part.case === "progress") {
      progress(m.part.value.fraction, m.part.value.stage);
    } else if (m.part.case === "header") {
      header = m.part.value;
      parts = new PartDecoder(Number(header.bytes), header.partBytes.map(Number));
      headerTime = performance.now();
    } else if (m.part.case === "chunk") {
      if (!parts) throw new Error("the server sent mesh bytes before the header");
      parts.add(m.part.value);
    }
  }
  if (!header || !parts) return undefined;
  const decoder = parts;
  return {
    header,
    bytes: decoder.received,
    headerTime,
    geometry: async () => (decoder.received > 0 ? decoder.geometry() : new THREE.BufferGeometry()),
  };
}

// The bytes of `request`'s answer in one piece (the request asks for one
// Draco stream or a .glb, without progress).
export async function fetchMeshFile(request: object): Promise<Blob> {
  const chunks: Uint8Array[] = [];
  for await (const m of client.extract(create(ExtractRequestSchema, request as never))) {
    if (m.part.case === "chunk") chunks.push(m.part.value);
  }
  return new Blob(chunks as BlobPart[], { type: "application/octet-stream" });
}
