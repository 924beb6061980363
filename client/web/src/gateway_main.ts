// ariso-gateway: the viewer and the Connect / gRPC-Web protocols for
// browsers, forwarded to ariso-server over gRPC.
import * as fs from "node:fs";
import * as http from "node:http";
import * as path from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";

import { createGateway } from "./gateway.js";

const HELP = `ariso-gateway: ariso in a browser. Serves the viewer at / and the Connect
and gRPC-Web protocols at /ariso.v1.IsosurfaceService/METHOD, and forwards
every call to ariso-server over gRPC (streams as they come, the
authorization and x-ariso-volume metadata, deadlines, cancellation).

Usage: ariso-gateway [--listen HOST:PORT] [--upstream HOST:PORT] [options]

  --listen HOST:PORT      where browsers connect (default 127.0.0.1:8080;
                          port 0 picks a free one, printed)
  --upstream HOST:PORT    ariso-server, or the load balancer in front of
                          replicas (default 127.0.0.1:50051)
  --upstream-tls-ca FILE  TLS to the upstream, trusting this PEM CA
  --static DIR            the viewer's files (default: the built viewer)
  --timeout S             deadline of a call that brings none (default 600)
  --quiet                 no line per call on stderr
  -h, --help              this text

Example: curl -X POST http://127.0.0.1:8080/ariso.v1.IsosurfaceService/ListVolumes \\
           -H 'Content-Type: application/json' -d '{}'`;

function fail(message: string): never {
  process.stderr.write(`ariso-gateway: ${message}\n`);
  process.exit(2);
}

function hostPort(flag: string, value: string): [string, number] {
  const at = value.lastIndexOf(":");
  const port = Number(value.slice(at + 1));
  if (at <= 0 || !Number.isInteger(port) || port < 0 || port > 65535) fail(`${flag} wants HOST:PORT, not '${value}'`);
  return [value.slice(0, at).replace(/^\[(.*)\]$/, "$1"), port];
}

let args;
try {
  args = parseArgs({
    options: {
      listen: { type: "string", default: "127.0.0.1:8080" },
      upstream: { type: "string", default: "127.0.0.1:50051" },
      "upstream-tls-ca": { type: "string" },
      static: { type: "string" },
      timeout: { type: "string", default: "600" },
      quiet: { type: "boolean", default: false },
      help: { type: "boolean", short: "h", default: false },
    },
  }).values;
} catch (e) {
  fail(`${(e as Error).message} (see --help)`);
}
if (args.help) {
  process.stdout.write(HELP + "\n");
  process.exit(0);
}
const [host, port] = hostPort("--listen", args.listen!);
hostPort("--upstream", args.upstream!);
const timeout = Number(args.timeout);
if (!(timeout > 0 && timeout <= 1e6)) fail(`--timeout wants seconds in (0, 1e6], not '${args.timeout}'`);
const here = path.dirname(fileURLToPath(import.meta.url));
const staticDir = args.static ?? path.join(here, "www");
if (!fs.existsSync(path.join(staticDir, "index.html"))) {
  fail(`no viewer in ${staticDir} (build it: cd client/web && npm ci && npm run build, or pass --static)`);
}
let upstreamCa: Buffer | undefined;
if (args["upstream-tls-ca"]) {
  try {
    upstreamCa = fs.readFileSync(args["upstream-tls-ca"]);
  } catch (e) {
    fail(`--upstream-tls-ca: ${(e as Error).message}`);
  }
}

const listener = createGateway({
  upstream: args.upstream!,
  upstreamCa,
  staticDir,
  defaultTimeoutMs: timeout * 1000,
  log: args.quiet ? undefined : (line) => process.stderr.write(`ariso-gateway: ${line}\n`),
});
const server = http.createServer(listener);
server.on("error", (e) => fail(`cannot listen on ${args.listen}: ${e.message}`));
server.listen(port, host, () => {
  const address = server.address() as { port: number };
  const shown = host.includes(":") ? `[${host}]` : host;
  process.stderr.write(
    `ariso-gateway: listening on http://${shown}:${address.port}/ (upstream ${args.upstream}` +
      `${upstreamCa ? ", TLS" : ""})\n`,
  );
});
for (const signal of ["SIGINT", "SIGTERM"] as const) {
  process.on(signal, () => {
    process.stderr.write(`ariso-gateway: ${signal}, shutting down\n`);
    server.close(() => process.exit(0));
    server.closeAllConnections();
  });
}
