// The gateway against a real ariso-server: a streamed mesh byte for byte,
// deadlines, cancellation and metadata forwarded, the upstream down or
// silent, and the Connect protocol's JSON as curl sends it.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync, spawn } from "node:child_process";
import * as fs from "node:fs";
import * as http2 from "node:http2";
import * as net from "node:net";
import * as os from "node:os";
import * as path from "node:path";

import { Code, ConnectError, createClient } from "@connectrpc/connect";
import { createConnectTransport, createGrpcTransport, createGrpcWebTransport } from "@connectrpc/connect-node";

import { IsosurfaceService } from "../dist/isosurface_pb.js";
import { SERVER, SHARED, startGateway, startServer } from "./processes.mjs";

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "ariso-gateway-test-"));
const catalog = path.join(tmp, "catalog.toml");
// embryo's cold adaptive extraction takes seconds: long enough to cancel.
fs.writeFileSync(catalog, `[[volume]]\nid = "genus2"\npath = "synth:genus2"\n` +
  `[[volume]]\nid = "embryo"\npath = "${path.join(SHARED, "data/embryo.nrrd")}"\nisovalue = 60\n`);
let server, gateway;
before(async () => {
  server = await startServer(["--catalog", catalog]);
  gateway = await startGateway(server.address, ["--quiet"]);
});
after(async () => {
  await gateway?.stop();
  await server?.stop();
  fs.rmSync(tmp, { recursive: true, force: true });
});

const direct = () => createClient(IsosurfaceService, createGrpcTransport({ baseUrl: `http://${server.address}` }));
const browser = (protocol = "connect") => {
  const make = protocol === "connect" ? createConnectTransport : createGrpcWebTransport;
  return createClient(IsosurfaceService, make({ baseUrl: gateway.url, httpVersion: "1.1", useBinaryFormat: true }));
};

async function collect(stream) {
  const out = { header: undefined, chunks: [], progress: 0 };
  for await (const m of stream) {
    if (m.part.case === "header") out.header = m.part.value;
    else if (m.part.case === "chunk") out.chunks.push(m.part.value);
    else if (m.part.case === "progress") ++out.progress;
  }
  out.bytes = Buffer.concat(out.chunks);
  return out;
}

async function stats() {
  return direct().getStats({});
}

test("a streamed mesh comes through byte for byte, over Connect and gRPC-Web", async () => {
  const request = { volumeId: "genus2", isovalue: 0.02, full: true };
  const want = await collect(direct().extract(request));
  assert.ok(want.bytes.length > 1000);
  for (const protocol of ["connect", "grpc-web"]) {
    const got = await collect(browser(protocol).extract(request));
    assert.equal(got.header.triangles, want.header.triangles, protocol);
    assert.equal(got.header.bytes, BigInt(want.bytes.length), protocol);
    assert.deepEqual(got.bytes, want.bytes, protocol);
  }
});

test("progress messages are forwarded as they come, before the header", async () => {
  const order = [];
  for await (const m of browser().extract({ volumeId: "genus2", isovalue: 0.031, progress: true })) {
    order.push(m.part.case);
  }
  assert.ok(order.indexOf("progress") >= 0 && order.indexOf("progress") < order.indexOf("header"), order.join());
});

test("the browser's deadline reaches the server", async () => {
  const meshes = (await stats()).caches.find((c) => c.name === "mesh").computed;
  const start = performance.now();
  await assert.rejects(
    collect(browser().extract({ volumeId: "embryo", isovalue: 61 }, { timeoutMs: 400 })),
    (e) => ConnectError.from(e).code === Code.DeadlineExceeded,
  );
  assert.ok(performance.now() - start < 3000);
  // The server stopped its work too: nothing in flight, no mesh made.
  let s;
  for (let i = 0; i < 200 && (s = await stats()).inflight !== 0; ++i) await new Promise((r) => setTimeout(r, 10));
  assert.equal(s.inflight, 0);
  assert.equal(s.caches.find((c) => c.name === "mesh").computed, meshes);
});

test("a cancelled call is cancelled on the server", async () => {
  const before = (await stats()).cancelledRequests;
  const abort = new AbortController();
  await assert.rejects(
    (async () => {
      for await (const m of browser().extract({ volumeId: "embryo", isovalue: 62, progress: true }, { signal: abort.signal })) {
        if (m.part.case === "progress") abort.abort();  // the work has started
      }
    })(),
    (e) => ConnectError.from(e).code === Code.Canceled,
  );
  let s;
  for (let i = 0; i < 300 && (s = await stats()).cancelledRequests === before; ++i) {
    await new Promise((r) => setTimeout(r, 10));
  }
  assert.equal(s.cancelledRequests, before + 1n);
});

test("the Connect protocol's JSON works as curl sends it", async () => {
  const r = await fetch(`${gateway.url}/ariso.v1.IsosurfaceService/ListVolumes`, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: "{}",
  });
  assert.equal(r.status, 200);
  const body = await r.json();
  assert.deepEqual(body.volumes.map((v) => v.id), ["genus2", "embryo"]);
  const bad = await fetch(`${gateway.url}/ariso.v1.IsosurfaceService/GetVolume`, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: '{"volumeId": "nope"}',
  });
  assert.equal(bad.status, 404);
  assert.equal((await bad.json()).code, "not_found");
});

test("authorization is forwarded to a server that wants a token", async () => {
  const token = path.join(tmp, "token");
  fs.writeFileSync(token, "s3cret\n");
  const guarded = await startServer(["--token-file", token]);
  const g = await startGateway(guarded.address, ["--quiet"]);
  try {
    const c = createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    await assert.rejects(c.listVolumes({}), (e) => ConnectError.from(e).code === Code.Unauthenticated);
    const ok = await c.listVolumes({}, { headers: { authorization: "Bearer s3cret" } });
    assert.ok(ok.volumes.length > 0);
  } finally {
    await g.stop();
    await guarded.stop();
  }
});

test("TLS to the upstream, trusting --upstream-tls-ca", async () => {
  execFileSync("openssl", ["req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=localhost",
                           "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost", "-keyout", path.join(tmp, "key.pem"),
                           "-out", path.join(tmp, "cert.pem")], { stdio: "ignore" });
  const secure = await startServer(["--tls-cert", path.join(tmp, "cert.pem"), "--tls-key", path.join(tmp, "key.pem")]);
  const trusting = await startGateway(secure.address, ["--quiet", "--upstream-tls-ca", path.join(tmp, "cert.pem")]);
  const plain = await startGateway(secure.address, ["--quiet", "--timeout", "5"]);
  try {
    const via = (g) => createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    assert.ok((await via(trusting).listVolumes({})).volumes.length > 0);
    await assert.rejects(via(plain).listVolumes({}), (e) => ConnectError.from(e).code !== Code.OK);
  } finally {
    await plain.stop();
    await trusting.stop();
    await secure.stop();
  }
});

// An HTTP/2 peer that records the headers of the calls it gets and answers
// each with a gRPC status: it observes what the gateway sends upstream.
async function recordingUpstream() {
  const seen = [];
  const h2 = http2.createServer();
  h2.on("stream", (stream, headers) => {
    seen.push(headers);
    stream.respond({ ":status": 200, "content-type": "application/grpc", "grpc-status": "5", "grpc-message": "seen" },
                   { endStream: true });
  });
  await new Promise((r) => h2.listen(0, "127.0.0.1", r));
  return { seen, address: `127.0.0.1:${h2.address().port}`, close: () => new Promise((r) => h2.close(r)) };
}

test("x-ariso-volume and the deadline go upstream; other headers do not", async () => {
  const upstream = await recordingUpstream();
  const g = await startGateway(upstream.address, ["--quiet"]);
  try {
    const c = createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    await assert.rejects(
      c.getVolume({ volumeId: "head" }, { timeoutMs: 5000, headers: { authorization: "Bearer t", cookie: "a=b" } }),
      (e) => ConnectError.from(e).code === Code.NotFound,
    );
    await assert.rejects(c.getVolume({ volumeId: "head" }, { headers: { "x-ariso-volume": "other" } }));
    const [first, second] = upstream.seen;
    assert.equal(first[":path"], "/ariso.v1.IsosurfaceService/GetVolume");
    assert.equal(first["authorization"], "Bearer t");
    assert.equal(first["x-ariso-volume"], "head");  // from the request, for the load balancer's hash
    assert.equal(first["cookie"], undefined);
    assert.match(first["grpc-timeout"], /^\d+m$/);
    assert.ok(Number(first["grpc-timeout"].slice(0, -1)) <= 5000);
    assert.equal(second["x-ariso-volume"], "other");  // the browser's own wins
    assert.match(second["grpc-timeout"], /^\d+m$/);  // the gateway's default deadline
  } finally {
    await g.stop();
    await upstream.close();
  }
});

// A loopback port nothing listens on (now).
async function freePort() {
  const probe = net.createServer();
  await new Promise((r) => probe.listen(0, "127.0.0.1", r));
  const port = probe.address().port;
  await new Promise((r) => probe.close(r));
  return port;
}

test("an upstream that stays down gives UNAVAILABLE after the retries, naming it", async () => {
  const port = await freePort();
  const g = await startGateway(`127.0.0.1:${port}`, ["--quiet"]);
  try {
    const c = createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    const start = performance.now();
    await assert.rejects(c.listVolumes({}), (e) => {
      const c = ConnectError.from(e);
      return c.code === Code.Unavailable && c.rawMessage.includes(`127.0.0.1:${port}`);
    });
    assert.ok(performance.now() - start < 10000);  // the retries take about 7 s
  } finally {
    await g.stop();
  }
});

test("an upstream that comes up during the retries answers", async () => {
  const port = await freePort();
  const g = await startGateway(`127.0.0.1:${port}`, ["--quiet"]);
  let server;
  try {
    const c = createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    const answer = c.listVolumes({});
    await new Promise((r) => setTimeout(r, 200));  // the first attempts fail
    server = spawn(SERVER, ["--listen", `127.0.0.1:${port}`, "--quiet"], { stdio: "ignore" });
    const volumes = (await answer).volumes.map((v) => v.id);
    assert.ok(volumes.includes("genus2"), volumes.join(" "));
  } finally {
    server?.kill("SIGTERM");
    await g.stop();
  }
});

test("an upstream that never answers gives DEADLINE_EXCEEDED, never a hang", async () => {
  const sockets = [];
  const silent = net.createServer((s) => sockets.push(s));  // accepts, says nothing
  await new Promise((r) => silent.listen(0, "127.0.0.1", r));
  const g = await startGateway(`127.0.0.1:${silent.address().port}`, ["--quiet", "--timeout", "1"]);
  try {
    const c = createClient(IsosurfaceService, createConnectTransport({ baseUrl: g.url, httpVersion: "1.1" }));
    const start = performance.now();
    await assert.rejects(c.listVolumes({}), (e) => ConnectError.from(e).code === Code.DeadlineExceeded);
    const ms = performance.now() - start;
    assert.ok(ms > 900 && ms < 5000, `${ms} ms`);
  } finally {
    await g.stop();
    for (const s of sockets) s.destroy();
    await new Promise((r) => silent.close(r));
  }
});
