#!/usr/bin/env python3
"""Fails when an #include points the wrong way between the layers of core/.

The layers and what each may include (docs/architecture.md, core/CMakeLists.txt):
a file in core/ariso/LAYER/ may include "ariso/L/..." only for L in
ALLOWED[LAYER]; the tests of an algorithm layer (tests/LAYER/) and the shared
test helpers (tests/*.h) include no file formats (volumes, meshes) and no
product, so they link neither Draco, OpenEXR nor zlib. Prints every offending
line and exits 1.

  tools/check_layers.py [SOURCE_DIR]
"""
import pathlib
import re
import sys

ALLOWED = {
    "base": {"base"},
    "volumes": {"base", "volumes"},
    "meshes": {"base", "volumes", "meshes"},
    "analysis": {"base", "analysis"},
    "adaptive": {"base", "adaptive"},
    "extract": {"base", "adaptive", "analysis", "extract"},
    "fourd": {"base", "adaptive", "analysis", "extract", "fourd"},
    "product": {"base", "adaptive", "analysis", "extract", "fourd", "volumes", "meshes", "product"},
}
ALGORITHM_TESTS = {"base", "analysis", "adaptive", "extract", "fourd"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def includes(path):
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        m = INCLUDE.match(line)
        if m:
            yield number, m.group(1)


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    core = root / "core" / "ariso"
    errors = []
    for path in sorted(core.rglob("*")):
        if path.suffix not in (".h", ".cc"):
            continue
        rel = path.relative_to(root)
        layer = path.relative_to(core).parts[0]
        if layer not in ALLOWED or len(path.relative_to(core).parts) != 2:
            errors.append(f"{rel}: not in a layer folder core/ariso/{{{','.join(ALLOWED)}}}/")
            continue
        for number, name in includes(path):
            parts = name.split("/")
            if parts[0] == "ariso":
                if len(parts) != 3 or parts[1] not in ALLOWED:
                    errors.append(f"{rel}:{number}: \"{name}\" is not ariso/LAYER/FILE")
                elif parts[1] not in ALLOWED[layer]:
                    errors.append(f"{rel}:{number}: {layer} includes \"{name}\"; {layer} may include "
                                  f"{', '.join(sorted(ALLOWED[layer]))}")
            elif "/" not in name:
                errors.append(f"{rel}:{number}: \"{name}\" is outside the library (core/ariso includes only its own layers)")
    tests = root / "tests"
    checked = [p for layer in ALGORITHM_TESTS for p in (tests / layer).glob("*.cc")] + list(tests.glob("*.h"))
    for path in sorted(checked):
        for number, name in includes(path):
            parts = name.split("/")
            if parts[0] == "ariso" and len(parts) == 3 and parts[1] in ("volumes", "meshes", "product"):
                errors.append(f"{path.relative_to(root)}:{number}: an algorithm test or shared helper includes "
                              f"\"{name}\" (file formats and products are tested in tests/volumes, tests/meshes, tests/data, tests/cli)")
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} include(s) point the wrong way")
        return 1
    print(f"layers: every include of core/ariso and of the algorithm tests points one way")
    return 0


if __name__ == "__main__":
    sys.exit(main())
