// npm run build: the message code from proto/ (protoc + protoc-gen-es, into
// gen/), the gateway (dist/gateway.js) and the viewer (dist/www/: the page,
// its bundle and three's Draco decoder), all from this folder's sources and
// node_modules; nothing is fetched.
import { execFileSync } from "node:child_process";
import { cpSync, mkdirSync, rmSync } from "node:fs";
import * as esbuild from "esbuild";

const proto = "../../proto";
rmSync("gen", { recursive: true, force: true });
mkdirSync("gen");
execFileSync("protoc", [
  `-I${proto}`,
  "--plugin=protoc-gen-es=node_modules/.bin/protoc-gen-es",
  "--es_out=gen",
  "--es_opt=target=ts,import_extension=js",
  `${proto}/ariso/v1/isosurface.proto`,
], { stdio: "inherit" });

rmSync("dist", { recursive: true, force: true });
await esbuild.build({
  entryPoints: { gateway: "src/gateway_main.ts", isosurface_pb: "gen/ariso/v1/isosurface_pb.ts", view_state: "src/view_state.ts", weld: "src/weld.ts", normals: "src/normals.ts",
                 framing: "src/framing.ts" },
  outdir: "dist",
  bundle: true,
  platform: "node",
  format: "esm",
  target: "node20",
  packages: "external",
  logLevel: "warning",
});
await esbuild.build({
  entryPoints: { viewer: "src/viewer.ts" },
  outdir: "dist/www",
  bundle: true,
  platform: "browser",
  format: "esm",
  target: "es2022",
  sourcemap: true,
  logLevel: "warning",
});
cpSync("www", "dist/www", { recursive: true });
mkdirSync("dist/www/draco");
for (const f of ["draco_wasm_wrapper.js", "draco_decoder.wasm"]) {
  cpSync(`node_modules/three/examples/jsm/libs/draco/${f}`, `dist/www/draco/${f}`);
}
console.log("built dist/gateway.js, dist/isosurface_pb.js, dist/view_state.js, dist/weld.js, dist/normals.js, dist/framing.js (for the tests) and dist/www/");
