#!/usr/bin/python3
"""Measures and fits the working-memory costs of core/ariso/product/work_estimate.cc.

The estimate's bytes per counted unit are measured: run computations through a
real ariso-server one at a time (after a tiny one, which makes the server hand
its freed memory back), take each one's peak resident memory (VmHWM, reset
through /proc/PID/clear_refs) above VmRSS before it, and fit per kind of
computation a linear program: the least worst ratio of estimate to peak with
the estimate never below a peak (peaks under 16 MiB count as 16 MiB), and
within 2 % of that worst ratio the least mean ratio. Refit
whenever the pipeline's memory changes.

  tools/fit_work_costs.py cases > cases.txt            computations on the shared data and built-in volumes
  tools/fit_work_costs.py measure cases.txt out.jsonl  run them (build/release binaries; appends)
      [--volumes FILE] [--server-args "ARGS"]             (default "--cache-mb 60000 --work-mb 1000000")
  tools/fit_work_costs.py fit out.jsonl...             the table rows of work_estimate.cc, with 5 % added

A cases line is `LABEL VOLUME-ID CLIENT-ARGS...`; VOLUME-ID is one of VOLUMES
below (or of a file given as `measure --volumes FILE`, lines `ID PATH`). Needs
Debian's python3-scipy (deploy/install-deps.sh --bench). Environment:
ARISO_SHARED_DIR (default ../shared).
"""
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("ARISO_SHARED_DIR", os.path.join(ROOT, "..", "shared"))
BIN = os.path.join(ROOT, "build", "release")
FLOOR = 16 << 20
MARGIN = 1.05

# id: (path, dims, isovalue, another isovalue, band)
VOLUMES = {
    "headsq": ("data/ct_head_headsq.nrrd", (64, 64, 93), 1150, 500, (1050, 1250)),
    "cranium": ("data/ct_head_cranium0051.nrrd", (256, 256, 108), 300, -400, (200, 400)),
    "walnut": ("data/walnut_ct.nrrd", (128, 96, 114), 4000, 8000, (3000, 5000)),
    "neghip": ("data/neghip.nrrd", (66, 66, 66), 64, 128, (40, 90)),
    "nucleon": ("data/nucleon.nrrd", (41, 41, 41), 128, 180, (100, 150)),
    "hydrogen": ("data/hydrogen.nrrd", (64, 64, 64), 0.05, 0.1, (0.03, 0.08)),
    "ironprot": ("data/ironprot.nrrd", (68, 68, 68), 64, 128, (40, 90)),
    "carotid": ("data/carotid.nrrd", (76, 49, 45), 200, 100, (150, 250)),
    "embryo": ("data/embryo.nrrd", (256, 256, 256), 60, 34, (40, 80)),
    "chris": ("data/mri_t1_chris.nrrd", (188, 256, 190), 55, 115, (45, 65)),
    "nsphere": ("cases/noisy-sphere-96.nrrd", (96, 96, 96), 30, 35, (20, 40)),
    "genus2b": ("synth:genus2:256,192,192", (256, 192, 192), 0, 0.05, (-0.05, 0.05)),
    "ml256": ("synth:marschner-lobb:256,256,256", (256, 256, 256), 0.5, 0.3, (0.4, 0.6)),
    "gyroidn": ("synth:gyroid:128,128,128:0.05:3", (128, 128, 128), 0, 0.3, (-0.1, 0.1)),
    "torusn": ("synth:torus:128,128,128:0.02:7", (128, 128, 128), 0, 0.05, (-0.05, 0.05)),
    "spheren": ("synth:sphere:128,128,128:0.1:7", (128, 128, 128), 0, 0.2, (-0.1, 0.1)),
    "tangle128": ("synth:tangle:128,128,128", (128, 128, 128), 0, 1, (-0.5, 0.5)),
    "asl": ("data/mri4d_asl_mpld.nrrd", (64, 64, 24, 25), 615, 800, (500, 700)),
    "fmri": ("data/fmri4d_nibabel_example4d.nrrd", (128, 96, 24, 2), 250, 150, (200, 300)),
    "spheres": ("synth:moving-spheres", (48, 48, 48, 24), 0.5, 0.3, (0.4, 0.6)),
    "spheresn": ("synth:moving-spheres:48,48,48,24:0.05:5", (48, 48, 48, 24), 0.5, 0.7, (0.4, 0.6)),
    "spheres64": ("synth:moving-spheres:64,64,64,32:0.02:4", (64, 64, 64, 32), 0.5, 0.3, (0.4, 0.6)),
    "tiny": ("synth:sphere:8,8,8", (8, 8, 8), 0, 0, (0, 0)),
}

# The table's rows (work_estimate.cc, enum Model) and the terms each may use.
ROWS = {
    "kFull3": ["fixed", "iso_vertices", "iso_simplices", "normal_vertices"],
    "kFull4": ["fixed", "vertices", "iso_vertices", "iso_simplices"],
    "kFullLift": ["fixed", "iso_vertices", "iso_simplices", "lift_bytes"],
    "kCold3": ["fixed", "vertices", "iso_simplices", "active_cubes", "rough_cubes_4", "rough_cubes_8", "roi_cubes"],
    "kColdBand3": ["fixed", "vertices", "iso_simplices", "active_cubes", "rough_cubes_4", "rough_cubes_8"],
    "kColdChecked3": ["fixed", "vertices", "iso_simplices", "rough_cubes_4", "rough_cubes_8"],
    "kCold4": ["fixed", "vertices", "iso_simplices", "active_cubes", "rough_cubes_4", "rough_cubes_8"],
    "kColdLift": ["fixed", "vertices", "iso_simplices", "active_cubes", "rough_cubes_4", "rough_cubes_8", "lift_bytes"],
    "kPartition3": ["fixed", "cut_elements", "edges", "normal_vertices"],
    "kPartition4": ["fixed", "cut_elements", "edges"],
    "kTets4": ["fixed", "slice_tets", "tets"],
    "kTetsLift": ["fixed", "slice_tets", "tets"],
}
FIELD = {"fixed": "fixed", "vertices": "vertex", "iso_vertices": "iso_vertex", "iso_simplices": "iso_simplex",
         "active_cubes": "active", "rough_cubes_4": "rough4", "rough_cubes_8": "rough8", "roi_cubes": "roi_cube",
         "cut_elements": "cut_element", "edges": "edge", "slice_tets": "slice_tet", "tets": "tet",
         "normal_vertices": "normal_vertex", "lift_bytes": "lift"}


def cases():
    for v, (_, dims, iso, iso2, (lo, hi)) in VOLUMES.items():
        if v == "tiny":
            continue
        mid, band = (lo + hi) / 2, f"{lo}:{hi}"
        if len(dims) == 4:
            t = (dims[3] - 1) / 2
            for line in (f"cold {v} --iso {iso}", f"full {v} --iso {iso} --full", f"slice {v} --iso {iso} --time {t}",
                         f"band {v} --iso {mid} --band {band}", f"warm {v} --iso {lo + 0.3 * (hi - lo)} --band {band}",
                         f"cold2 {v} --iso {iso2}"):
                label, rest = line.split(" ", 1)
                print(f"{v}-{label} {rest}")
            continue
        roi = ",".join(str(d // 4) for d in dims) + ":" + ",".join(str(d // 2) for d in dims)
        band2 = f"{lo - 0.1 * (hi - lo)}:{hi}"
        for line in (f"cold {v} --iso {iso}", f"cold2 {v} --iso {iso2}", f"full {v} --iso {iso} --full",
                     f"fullnorm {v} --iso {iso2} --full --normals", f"band {v} --iso {mid} --band {band}",
                     f"warm {v} --iso {lo + 0.3 * (hi - lo)} --band {band}", f"band2 {v} --iso {mid} --band {band2}",
                     f"warmnorm4 {v} --iso {lo + 0.6 * (hi - lo)} --band {band2} --normals --draco-parts 4",
                     f"clean {v} --iso {iso} --min-component 100", f"roi {v} --iso {iso} --roi {roi}",
                     f"norm {v} --iso {iso2} --normals --max-box 16", f"maxerr {v} --iso {iso} --max-error 0.5",
                     f"intfull {v} --isovalues {lo},{hi} --full --iso 0",
                     f"int {v} --isovalues {lo},{mid},{hi} --iso 0",
                     f"intb {v} --isovalues {lo},{hi} --boundary --iso 0",
                     f"intt {v} --isovalues {lo},{hi} --time 0.5 --iso 0"):
            label, rest = line.split(" ", 1)
            print(f"{v}-{label} {rest}")


def measure(cases_file, out_file, volumes_file=None, server_args="--cache-mb 60000 --work-mb 1000000"):
    volumes = {v: (p if p.startswith("synth:") else os.path.join(SHARED, p)) for v, (p, *_) in VOLUMES.items()}
    if volumes_file:
        volumes.update(line.split() for line in open(volumes_file) if line.strip())
    lines = [line.split() for line in open(cases_file) if line.strip() and not line.startswith("#")]
    used = sorted({c[1] for c in lines} | {"tiny"})
    tmp = f"/tmp/fit_work_costs.{os.getpid()}"
    os.makedirs(tmp, exist_ok=True)
    with open(f"{tmp}/catalog.toml", "w") as f:
        for v in used:
            f.write(f'[[volume]]\nid = "{v}"\npath = "{volumes[v]}"\n\n')
    log = open(f"{tmp}/server.log", "w")
    server = subprocess.Popen([f"{BIN}/server/ariso-server", "--listen", "127.0.0.1:0", "--catalog",
                               f"{tmp}/catalog.toml"] + server_args.split(), stderr=log)
    address = None
    while address is None:
        time.sleep(0.1)
        m = re.search(r"listening on (127\.0\.0\.1:\d+)", open(f"{tmp}/server.log").read())
        address = m and m.group(1)
        if server.poll() is not None:
            sys.exit(open(f"{tmp}/server.log").read())
    client = [f"{BIN}/client/ariso-client", "--server", address, "--timeout", "3600"]
    dims = {line.split()[0]: len(line.split()[2].split("x")) for line in
            subprocess.run(client + ["list"], capture_output=True, text=True).stdout.splitlines()}

    def status(key):
        for line in open(f"/proc/{server.pid}/status"):
            if line.startswith(key):
                return int(line.split()[1]) * 1024

    failed = False
    with open(out_file, "a") as out:
        for n, (label, volume, *args) in enumerate(lines):
            subprocess.run(client + ["extract", "tiny", "--full", "--iso", f"0.{1000 + n}", "--out", f"{tmp}/t.drc"],
                           capture_output=True)
            before = status("VmRSS:")
            open(f"/proc/{server.pid}/clear_refs", "w").write("5")
            start = time.monotonic()
            # .vtk takes every mesh a query returns: triangles, Draco parts, tetrahedra.
            r = subprocess.run(client + ["extract", volume, *args, "--stats", f"{tmp}/h.json", "--no-topology",
                                         "--out", f"{tmp}/m.vtk"], capture_output=True, text=True)
            peak = status("VmHWM:") - before
            if r.returncode != 0:
                print(label, "failed:", r.stderr.strip()[:300], file=sys.stderr)
                failed = True
                continue
            work = json.load(open(f"{tmp}/h.json")).get("work", {})
            record = dict(label=label, volume=volume, args=args, dimension=dims[volume], kind=work.get("kind"),
                          estimate=work.get("estimate_bytes"), terms=work.get("terms", {}), peak=peak,
                          seconds=round(time.monotonic() - start, 2))
            out.write(json.dumps(record) + "\n")
            out.flush()
            print(f"{label:34s} {record['kind']!s:16s} peak {peak / 2**20:8.1f} MiB  estimate "
                  f"{(record['estimate'] or 0) / 2**20:8.1f}", file=sys.stderr, flush=True)
    server.terminate()
    server.wait()
    return not failed


def row(r):
    a, k, four = r["args"], r["kind"], r["dimension"] == 4
    lift = "--isovalues" in a
    if k == "full":
        return "kFullLift" if lift else "kFull4" if four else "kFull3"
    if k == "from partition":
        return "kPartition4" if four else "kPartition3"
    if k == "from tetrahedra":
        return "kTetsLift" if lift else "kTets4"
    if lift:
        return "kColdLift"
    if four:
        return "kCold4"
    if "--max-error" in a and "--band" not in a:
        return "kColdChecked3"
    return "kColdBand3" if "--band" in a else "kCold3"


def term(r, name):
    t = r["terms"]
    if name == "fixed":
        return 1.0
    if name == "normal_vertices":
        return float(t.get("iso_vertices", 0) + t.get("edges", 0)) if "--normals" in r["args"] else 0.0
    return float(t.get(name, 0))


def fit(files):
    import numpy as np
    from scipy.optimize import linprog
    records = [json.loads(line) for f in files for line in open(f)]
    for name, keys in ROWS.items():
        rows = [r for r in records if row(r) == name]
        if not rows:
            print(f"    // {name}: no computations measured")
            continue
        x = np.array([[term(r, k) for k in keys] for r in rows])
        # An interval volume's lift is a term of its own (work_estimate.cc, Apply).
        y = np.array([max(float(r["peak"]), 1.0) for r in rows])
        floor = np.maximum(y, FLOOR)
        scale, top = np.maximum(x.max(axis=0), 1), floor.max()
        xs = x / scale
        # Variables: the costs, then t; minimize t with y <= x c <= t max(y, floor).
        a = [list(-xs[i]) + [0] for i in range(len(y))] + [list(xs[i]) + [-floor[i] / top] for i in range(len(y))]
        b = [-y[i] / top for i in range(len(y))] + [0] * len(y)
        bounds = [(0, None)] * len(keys) + [(1, None)]
        res = linprog([0] * len(keys) + [1], A_ub=a, b_ub=b, bounds=bounds, method="highs")
        # Among the costs within 2 % of that worst ratio, those of the least
        # mean ratio: the worst case alone leaves the rest free (a fixed part
        # of 86 MB where 14 MB did as well).
        bounds[-1] = (1, res.x[-1] * 1.02)
        mean = list((xs / floor[:, None]).sum(axis=0)) + [0]
        res = linprog(mean, A_ub=a, b_ub=b, bounds=bounds, method="highs")
        costs = res.x[:len(keys)] * top / scale * MARGIN
        lift = np.array([term(r, "lift_bytes") for r in rows])
        worst = (np.maximum(x @ costs, costs[0] + lift) / floor).max()
        fields = ", ".join(f".{FIELD[k]} = {round(c) if k == 'fixed' else float(f'{c:.3g}')}"
                           for k, c in zip(keys, costs) if c > 1e-6)
        print(f"    // {name} ({len(rows)}, {worst:.2f})\n    {{{fields}}},")


def main():
    if len(sys.argv) < 2 or sys.argv[1] not in ("cases", "measure", "fit"):
        sys.exit(__doc__)
    if sys.argv[1] == "cases":
        cases()
    elif sys.argv[1] == "measure":
        args, options = sys.argv[2:], {}
        for flag, name in (("--volumes", "volumes_file"), ("--server-args", "server_args")):
            if flag in args:
                i = args.index(flag)
                options[name] = args[i + 1]
                del args[i:i + 2]
        sys.exit(0 if measure(args[0], args[1], **options) else 1)
    else:
        fit(sys.argv[2:])


if __name__ == "__main__":
    main()
