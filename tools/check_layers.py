#!/usr/bin/env python3
"""Fails when an #include points the wrong way between the rooms of the tree.

The rule is written once, in CMake: each room (a folder: a layer of
core/ariso/, core/cli, proto, server, client, bench, a test folder) is the
sources of its targets, and a file of a room may include the files of its own
room and of the rooms whose targets its targets link directly
(target_link_libraries). CMake writes that as JSON at configure time
(ariso_write_layer_rules in cmake/layers.cmake: build/layer_rules.json); the
build runs this check before it compiles anything (target ariso_layer_check),
and Layers.IncludesPointOneWay runs it as a test.

Every include form counts: "x.h" and <x.h>, ariso/LAYER/x.h, relative paths
("../product/product.h"), a room's own short names ("engine.h"). An include
is resolved as the compiler would look for it in the tree: beside the
including file, then under each room's folder and core/; one that names no
file of the tree (the standard library, third-party and generated headers) is
not the tree's business. Prints every offending line and exits 1.

  tools/check_layers.py --rules build/release/layer_rules.json [SOURCE_DIR]
  tools/check_layers.py --rules ... --table   # the table of docs/architecture.md
  tools/check_layers.py --rules ... --check-doc docs/architecture.md
"""
import argparse
import json
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCES = (".h", ".cc")
TABLE_BEGIN = "<!-- layer table: tools/check_layers.py --table -->"
TABLE_END = "<!-- end layer table -->"


def load_rules(path):
    """{room folder: its record (folder, targets, may_include)}, from CMake's JSON."""
    rooms = json.loads(pathlib.Path(path).read_text(encoding="utf-8"))["rooms"]
    return {r["folder"]: r for r in rooms}


def room_of(rel, folders):
    """The room (the longest folder holding it) of a path relative to the root."""
    best = None
    for folder in folders:
        if rel == folder or rel.startswith(folder + "/"):
            if best is None or len(folder) > len(best):
                best = folder
    return best


def resolve(root, path, name, search):
    """The tree's file an include names, or None."""
    for base in [path.parent] + search:
        candidate = (base / name).resolve()
        try:
            candidate.relative_to(root)
        except ValueError:
            continue
        if candidate.is_file():
            return candidate
    return None


def check(root, rules):
    folders = list(rules)
    search = [root / f for f in folders] + [root / "core"]
    errors = []
    for folder in folders:
        for path in sorted((root / folder).glob("*")):
            if path.suffix not in SOURCES or not path.is_file():
                continue
            rel = path.relative_to(root).as_posix()
            allowed = set(rules[folder]["may_include"]) | {folder}
            lines = path.read_text(encoding="utf-8").splitlines()
            for number, line in enumerate(lines, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = resolve(root, path, m.group(2), search)
                if target is None:
                    continue
                to = room_of(target.relative_to(root).as_posix(), folders)
                if to is None:
                    errors.append(f"{rel}:{number}: includes {m.group(2)}, which is in no room of the tree")
                elif to not in allowed:
                    others = ", ".join(sorted(allowed - {folder}))
                    errors.append(f"{rel}:{number}: {folder} includes {m.group(2)} ({to}), but its targets "
                                  f"({', '.join(rules[folder]['targets'])}) link "
                                  f"{'only ' + others if others else 'no other room'}")
    # A folder of core/ariso that is no room: its files would escape the rule.
    for sub in sorted((root / "core" / "ariso").iterdir()):
        if sub.is_dir() and sub.relative_to(root).as_posix() not in rules:
            errors.append(f"{sub.relative_to(root)}: a folder of core/ariso that is no layer (core/CMakeLists.txt)")
    return errors


def table(rules):
    rows = ["| room | may include |", "|---|---|"]
    for folder in sorted(rules):
        may = ", ".join(f"`{f}`" for f in sorted(rules[folder]["may_include"])) or "—"
        rows.append(f"| `{folder}` | {may} |")
    return "\n".join(rows)


def check_doc(text, rules):
    """Whether the document's table holds this build's rows (rooms a build
    leaves out, such as bench without VTK, may stay in the document)."""
    begin, end = text.find(TABLE_BEGIN), text.find(TABLE_END)
    if begin < 0 or end < begin:
        return False
    doc = {line.split("|")[1].strip(): line for line in text[begin + len(TABLE_BEGIN):end].strip().splitlines()[2:]}
    ours = {line.split("|")[1].strip(): line for line in table(rules).splitlines()[2:]}
    return all(doc.get(room) == line for room, line in ours.items())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rules", required=True, help="layer_rules.json that CMake writes")
    parser.add_argument("--table", action="store_true", help="print the rooms' table (docs/architecture.md)")
    parser.add_argument("--check-doc", help="fail unless this document holds the table between its markers")
    parser.add_argument("--stamp", help="touch this file when the check passes (the build's)")
    parser.add_argument("root", nargs="?", default=".")
    args = parser.parse_args()
    rules = load_rules(args.rules)
    if args.table:
        print(table(rules))
        return 0
    root = pathlib.Path(args.root).resolve()
    errors = check(root, rules)
    if args.check_doc:
        if not check_doc((root / args.check_doc).read_text(encoding="utf-8"), rules):
            errors.append(f"{args.check_doc}: the table between '{TABLE_BEGIN}' and '{TABLE_END}' is not the one "
                          f"the CMake rules give; print it with tools/check_layers.py --rules {args.rules} --table")
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} include(s) or table(s) disagree with the layers CMake declares")
        return 1
    if args.stamp:
        pathlib.Path(args.stamp).touch()
    print(f"layers: every include of the {len(rules)} rooms points where their targets link")
    return 0


if __name__ == "__main__":
    sys.exit(main())
