#!/usr/bin/env python3
"""Checks deploy/ against the real programs: every server flag the systemd
unit, the container recipe and the Kubernetes manifests pass exists in
`ariso-server --help`; ports and probes agree; the catalog in the ConfigMap
is TOML with volume ids; the routing hashes on x-ariso-volume; memory
requests cover the cache and work budgets; the container's packages exist
in Debian's archive and own every library the server links; nginx accepts
deploy/nginx/ariso.conf.

  tools/check_deploy.py ROOT SERVER_BINARY
Exits 1 with one line per problem.
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile
import tomllib

import yaml

root, server = sys.argv[1], sys.argv[2]
problems = []


def problem(text):
    problems.append(text)


help_text = subprocess.run([server, "--help"], capture_output=True, text=True).stdout
server_flags = set(re.findall(r"^\s+(--[a-z][a-z-]*)", help_text, re.M))
if "--listen" not in server_flags:
    sys.exit(f"check_deploy: cannot read the flags of {server} --help")


def check_flags(where, args):
    for a in args:
        if a.startswith("--") and a.split("=")[0] not in server_flags:
            problem(f"{where}: {a.split('=')[0]} is not a flag of ariso-server")


def listen_port(where, args):
    for i, a in enumerate(args):
        if a.startswith("--listen"):
            value = a.split("=", 1)[1] if "=" in a else args[i + 1]
            return int(value.rsplit(":", 1)[1])
    problem(f"{where}: no --listen")
    return None


def memory_mib(text):
    units = {"Ki": 1 / 1024, "Mi": 1, "Gi": 1024, "Ti": 1024 * 1024}
    m = re.fullmatch(r"(\d+)(Ki|Mi|Gi|Ti)", str(text))
    return int(m.group(1)) * units[m.group(2)] if m else None


# --- systemd
unit = open(os.path.join(root, "deploy/systemd/ariso-server.service")).read()
execs = re.findall(r"^ExecStart=(.*)$", unit, re.M)
if len(execs) != 1:
    problem("systemd: want one ExecStart")
else:
    check_flags("systemd ExecStart", shlex.split(execs[0])[1:])
for setting in ("ARISO_CATALOG", "ARISO_CACHE_MB", "ARISO_WORK_MB", "ARISO_EXTRA"):
    if f"Environment={setting}=" not in unit:
        problem(f"systemd: no default for {setting}")
if not re.search(r"^User=(?!root)\S+", unit, re.M):
    problem("systemd: the service must run as a non-root User")

# --- container recipe
recipe = open(os.path.join(root, "deploy/Containerfile")).read()
if not re.search(r"^FROM debian:12", recipe, re.M):
    problem("Containerfile: the base must be Debian 12")
user = re.findall(r"^USER (\S+)", recipe, re.M)
if not user or user[-1] in ("root", "0"):
    problem("Containerfile: must end as a non-root USER")
install = re.search(r"apt-get install -y --no-install-recommends(.*?)&&", recipe, re.S)
packages = install.group(1).replace("\\", " ").split() if install else []
known = subprocess.run(["apt-cache", "policy", *packages], capture_output=True, text=True).stdout
for p in packages:
    if not re.search(rf"^{re.escape(p)}:\n\s+Installed: .*\n\s+Candidate: (?!\(none\))", known, re.M):
        problem(f"Containerfile: {p} is not a Debian package")
entry = re.search(r"^ENTRYPOINT (\[.*\])", recipe, re.M)
cmd = re.search(r"^CMD (\[.*\])", recipe, re.M)
args = (yaml.safe_load(entry.group(1)) if entry else [])[1:] + (yaml.safe_load(cmd.group(1)) if cmd else [])
check_flags("Containerfile", args)
exposed = re.findall(r"^EXPOSE (\d+)", recipe, re.M)
if exposed and listen_port("Containerfile", args) != int(exposed[0]):
    problem("Containerfile: EXPOSE differs from --listen's port")
# The packages that own the server's libraries (outside the base system).
ldd = subprocess.run(["ldd", server], capture_output=True, text=True).stdout
paths = []
for lib in re.findall(r"=> (/\S+)", ldd):
    real = os.path.realpath(lib)
    paths += [real, real.replace("/usr/lib/", "/lib/", 1)]
found = subprocess.run(["dpkg", "-S", *paths], capture_output=True, text=True).stdout
owners = {line.split(":")[0] for line in found.splitlines() if ": /" in line}
base = {"libc6", "libgcc-s1", "zlib1g"}
sanitizers = {o for o in owners if re.match(r"lib(a|ub|t|l)san\d", o)}  # a sanitizer build's runtime
for owner in sorted(owners - set(packages) - base - sanitizers):
    problem(f"Containerfile: the server links a library of {owner}, which it does not install")

# --- Kubernetes
docs = [d for d in yaml.safe_load_all(open(os.path.join(root, "deploy/k8s/ariso.yaml"))) if d]
kinds = {}
for d in docs:
    kinds.setdefault(d["kind"], []).append(d)
for kind in ("ConfigMap", "Service", "StatefulSet", "Ingress"):
    if kind not in kinds:
        problem(f"k8s: no {kind}")
if all(kind in kinds for kind in ("ConfigMap", "Service", "StatefulSet", "Ingress")):
    sts = kinds["StatefulSet"][0]
    pod = sts["spec"]["template"]
    labels = pod["metadata"]["labels"]
    if sts["spec"]["selector"]["matchLabels"] != labels:
        problem("k8s: the StatefulSet's selector does not match its pods' labels")
    container = next(c for c in pod["spec"]["containers"] if c["name"] == "ariso-server")
    args = container.get("args", [])
    check_flags("k8s StatefulSet", args)
    port = listen_port("k8s StatefulSet", args)
    ports = {p.get("name"): p["containerPort"] for p in container.get("ports", [])}
    if port not in ports.values():
        problem(f"k8s: --listen port {port} is not a containerPort")
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        spec = container.get(probe, {})
        if "grpc" not in spec or spec["grpc"].get("port") != port:
            problem(f"k8s: {probe} must be a gRPC probe (grpc.health.v1) on port {port}")
        if spec.get("grpc", {}).get("service", "") != "":
            problem(f"k8s: {probe} asks a health service the server does not report (only '')")
    flags = {a.split("=")[0]: a.split("=", 1)[1] for a in args if "=" in a}
    needed = int(flags.get("--cache-mb", 1024)) + int(flags.get("--work-mb", 4096))
    request = memory_mib(container.get("resources", {}).get("requests", {}).get("memory"))
    if request is None or request < needed:
        problem(f"k8s: the memory request ({request} MiB) is below --cache-mb + --work-mb ({needed} MiB)")
    mounts = {m["name"]: m for m in container.get("volumeMounts", [])}
    volumes = {v["name"]: v for v in pod["spec"].get("volumes", [])}
    for name, m in mounts.items():
        if name not in volumes:
            problem(f"k8s: mount {name} has no volume")
        if not m.get("readOnly"):
            problem(f"k8s: mount {name} must be read-only")
    catalog_flag = flags.get("--catalog", "")
    catalog_map = None
    for name, m in mounts.items():
        if catalog_flag.startswith(m["mountPath"].rstrip("/") + "/") and "configMap" in volumes.get(name, {}):
            catalog_map = volumes[name]["configMap"]["name"]
            key = catalog_flag[len(m["mountPath"].rstrip("/")) + 1:]
    maps = {c["metadata"]["name"]: c for c in kinds["ConfigMap"]}
    if catalog_map not in maps or key not in maps[catalog_map].get("data", {}):
        problem(f"k8s: --catalog {catalog_flag} is not a key of a mounted ConfigMap")
    else:
        catalog = tomllib.loads(maps[catalog_map]["data"][key])
        ids = [v.get("id") for v in catalog.get("volume", [])]
        if not ids or any(not re.fullmatch(r"[A-Za-z0-9_.-]{1,64}", str(i)) for i in ids):
            problem(f"k8s: the catalog's volume ids are missing or malformed: {ids}")
    headless = [s for s in kinds["Service"] if s["spec"].get("clusterIP") == "None"]
    if not headless or headless[0]["metadata"]["name"] != sts["spec"]["serviceName"]:
        problem("k8s: the StatefulSet's serviceName must be a headless Service")
    for s in kinds["Service"]:
        if s["spec"]["selector"] != labels:
            problem(f"k8s: Service {s['metadata']['name']} does not select the pods")
        for p in s["spec"]["ports"]:
            if p.get("targetPort") not in (port, *ports.keys()):
                problem(f"k8s: Service {s['metadata']['name']} targets {p.get('targetPort')}, not the gRPC port")
    annotations = kinds["Ingress"][0]["metadata"].get("annotations", {})
    if annotations.get("nginx.ingress.kubernetes.io/upstream-hash-by") != "$http_x_ariso_volume":
        problem("k8s: the Ingress must hash on $http_x_ariso_volume")
    if annotations.get("nginx.ingress.kubernetes.io/backend-protocol") != "GRPC":
        problem("k8s: the Ingress must speak gRPC to the replicas")

# --- nginx
conf = os.path.abspath(os.path.join(root, "deploy/nginx/ariso.conf"))
if "hash $http_x_ariso_volume consistent;" not in open(conf).read():
    problem("nginx: the upstream must hash on $http_x_ariso_volume consistent")
with tempfile.TemporaryDirectory() as prefix:
    os.makedirs(os.path.join(prefix, "tmp"))
    out = subprocess.run(["nginx", "-t", "-p", prefix, "-c", conf, "-e", os.path.join(prefix, "error.log")],
                         capture_output=True, text=True)
    if out.returncode != 0:
        problem("nginx -t: " + " / ".join(out.stderr.strip().splitlines()))

for p in problems:
    print("check_deploy:", p)
sys.exit(1 if problems else 0)
