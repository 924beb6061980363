// The gateway between browsers and ariso-server: it serves the Connect and
// gRPC-Web protocols (HTTP/1.1, what a browser speaks) at
// /ariso.v1.IsosurfaceService/METHOD and forwards every call to the
// upstream over gRPC (HTTP/2): each message of a stream as it comes, the
// `authorization` and `x-ariso-volume` metadata, the deadline and the
// cancellation. It also serves the viewer's static files.
//
// The forwarding is one function for every method of the service, taken
// from its descriptor: a method added to proto/ is forwarded without a
// change here.
//
// Retries: every ariso.v1 call is idempotent, so a call that broke because
// its replica died (UNAVAILABLE before an answer; CANCELLED, or INTERNAL
// for a reset stream, once nginx had begun answering: docs/reliability.md,
// "A replica that dies mid-call") is tried again with exponential backoff,
// 0.1 s doubling to 2 s, at most 8 attempts, within the call's deadline and
// while the browser waits (a call the browser cancelled is not). A stream's
// progress messages go to the browser as they come; its other messages
// (the header and the mesh's chunks) are held until the upstream's stream
// ended well, so that a broken attempt's part of a mesh never reaches the
// browser. That holds one mesh per call in the gateway's memory.
import * as fs from "node:fs";
import * as http from "node:http";
import * as path from "node:path";

import type { DescMethod } from "@bufbuild/protobuf";
import { Code, ConnectError, createClient, type HandlerContext, type ServiceImpl } from "@connectrpc/connect";
import { connectNodeAdapter, createGrpcTransport } from "@connectrpc/connect-node";

import { IsosurfaceService } from "../gen/ariso/v1/isosurface_pb.js";

export interface GatewayOptions {
  upstream: string;            // HOST:PORT of ariso-server or of the load balancer
  upstreamCa?: Buffer;         // PEM: TLS to the upstream, trusting this CA
  staticDir?: string;          // files served at / (index.html for /)
  defaultTimeoutMs: number;    // deadline of a call that brings none
  log?: (line: string) => void;
}

// The only request headers that go upstream (cookies and the like stay).
export const FORWARDED_HEADERS = ["authorization", "x-ariso-volume"];

type Client = ReturnType<typeof createClient<typeof IsosurfaceService>>;

// The upstream call's options: the time left before the deadline, the
// browser's abort signal and the forwarded headers. `x-ariso-volume`, the
// key the load balancer hashes on, is set from the request when the browser
// did not.
function callOptions(request: { volumeId?: string }, context: HandlerContext, deadline: number) {
  const headers = new Headers();
  for (const name of FORWARDED_HEADERS) {
    const value = context.requestHeader.get(name);
    if (value !== null) headers.set(name, value);
  }
  if (!headers.has("x-ariso-volume") && request.volumeId) headers.set("x-ariso-volume", request.volumeId);
  return { headers, signal: context.signal, timeoutMs: Math.max(1, Math.round(deadline - performance.now())) };
}

// 0.1 + 0.2 + ... + 2 s: about 7 s of retries, longer than nginx holds a
// failed replica down (fail_timeout 5 s) and than a replica takes to load.
export const MAX_ATTEMPTS = 8;

// Whether an upstream failure is a broken call worth making again (above):
// not one the browser cancelled.
function broken(e: unknown, context: HandlerContext) {
  const error = ConnectError.from(e);
  if (context.signal.aborted) return false;
  return error.code === Code.Unavailable || error.code === Code.Canceled ||
         (error.code === Code.Internal && /RST_STREAM|Stream removed|stream closed/i.test(error.rawMessage));
}

// After failed attempt `attempt`: waits and says true when another is worth
// making (a broken call, attempts and time left, the browser still there).
async function retryAfter(e: unknown, attempt: number, context: HandlerContext, deadline: number) {
  const wait = Math.min(100 * 2 ** (attempt - 1), 2000);
  if (!broken(e, context) || attempt >= MAX_ATTEMPTS || performance.now() + wait >= deadline) {
    return false;
  }
  await new Promise((resolve) => setTimeout(resolve, wait));
  return !context.signal.aborted;
}

// An upstream failure as the browser sees it: the upstream's code and
// message (not its response headers, whose content-type is gRPC's), and
// for UNAVAILABLE (refused, reset, unreachable) the upstream's address.
function upstreamError(e: unknown, options: GatewayOptions): ConnectError {
  const error = ConnectError.from(e);
  if (error.code === Code.Unavailable && !error.rawMessage.includes(options.upstream)) {
    return new ConnectError(`upstream ${options.upstream}: ${error.rawMessage}`, Code.Unavailable);
  }
  return new ConnectError(error.rawMessage, error.code);
}

function forwarder(client: Client, method: DescMethod, options: GatewayOptions) {
  const call = (client as unknown as Record<string, Function>)[method.localName].bind(client);
  const log = (request: { volumeId?: string }, start: number, code: string) =>
    options.log?.(`${method.name}${request.volumeId ? ` ${request.volumeId}` : ""}: ${code}, ${(performance.now() - start).toFixed(1)} ms`);
  // The error to give the browser, logged.
  const failed = (e: unknown, request: { volumeId?: string }, start: number) => {
    const error = upstreamError(e, options);
    log(request, start, Code[error.code]);
    return error;
  };
  const deadlineOf = (context: HandlerContext) => performance.now() + (context.timeoutMs() ?? options.defaultTimeoutMs);
  if (method.methodKind === "server_streaming") {
    return async function* (request: { volumeId?: string }, context: HandlerContext) {
      const start = performance.now(), deadline = deadlineOf(context);
      for (let attempt = 1; ; ++attempt) {
        const held: unknown[] = [];
        try {
          for await (const message of call(request, callOptions(request, context, deadline))) {
            if ((message as { part?: { case?: string } }).part?.case === "progress") {
              yield message;
            } else {
              held.push(message);
            }
          }
        } catch (e) {
          if (!(await retryAfter(e, attempt, context, deadline))) throw failed(e, request, start);
          continue;
        }
        log(request, start, attempt > 1 ? `ok after ${attempt} attempts` : "ok");
        yield* held;
        return;
      }
    };
  }
  return async function (request: { volumeId?: string }, context: HandlerContext) {
    const start = performance.now(), deadline = deadlineOf(context);
    for (let attempt = 1; ; ++attempt) {
      try {
        const response = await call(request, callOptions(request, context, deadline));
        log(request, start, attempt > 1 ? `ok after ${attempt} attempts` : "ok");
        return response;
      } catch (e) {
        if (!(await retryAfter(e, attempt, context, deadline))) throw failed(e, request, start);
      }
    }
  };
}

const CONTENT_TYPES: Record<string, string> = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".png": "image/png",
  ".svg": "image/svg+xml",
};

// GET of a file under `root` (index.html for a folder); 404 otherwise,
// never a file outside it.
function serveStatic(root: string, req: http.IncomingMessage, res: http.ServerResponse) {
  const url = new URL(req.url ?? "/", "http://gateway");
  let file = path.normalize(path.join(root, decodeURIComponent(url.pathname)));
  if (file !== root && !file.startsWith(root + path.sep)) file = "";
  if (file !== "" && fs.existsSync(file) && fs.statSync(file).isDirectory()) file = path.join(file, "index.html");
  if (req.method !== "GET" && req.method !== "HEAD") {
    res.writeHead(405, { "content-type": "text/plain" }).end("method not allowed\n");
  } else if (file === "" || !fs.existsSync(file)) {
    res.writeHead(404, { "content-type": "text/plain" }).end("not found\n");
  } else {
    res.writeHead(200, {
      "content-type": CONTENT_TYPES[path.extname(file)] ?? "application/octet-stream",
      "cache-control": "no-cache",
    });
    if (req.method === "HEAD") res.end();
    else fs.createReadStream(file).pipe(res);
  }
}

// The request listener: Connect / gRPC-Web for the service, the static
// files for everything else.
export function createGateway(options: GatewayOptions): http.RequestListener {
  const scheme = options.upstreamCa ? "https" : "http";
  const transport = createGrpcTransport({
    baseUrl: `${scheme}://${options.upstream}`,
    nodeOptions: options.upstreamCa ? { ca: options.upstreamCa } : {},
    readMaxBytes: 0xffffffff,
    acceptCompression: [],  // Draco and .tet bytes are compressed already
  });
  const client = createClient(IsosurfaceService, transport);
  const impl: Record<string, unknown> = {};
  for (const method of IsosurfaceService.methods) impl[method.localName] = forwarder(client, method, options);
  const root = options.staticDir ? path.resolve(options.staticDir) : undefined;
  return connectNodeAdapter({
    acceptCompression: [],  // gzip would cost ~70 ms per MiB of Draco bytes and save nothing
    routes: (router) => router.service(IsosurfaceService, impl as ServiceImpl<typeof IsosurfaceService>),
    fallback: (req, res) => {
      if (root) serveStatic(root, req as http.IncomingMessage, res as http.ServerResponse);
      else (res as http.ServerResponse).writeHead(404).end();
    },
  }) as http.RequestListener;
}
