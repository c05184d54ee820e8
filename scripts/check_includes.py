#!/usr/bin/env python3
"""Layering check: fails when a file includes an aerostack header whose target
its own target does not link.

  scripts/check_includes.py [BUILD_DIR]     (default: build)

Reads BUILD_DIR/aerostack_layers.txt (written by cmake, see
cmake/AerostackHelpers.cmake): every target, the files it lists and its
direct link dependencies. A header belongs to the target that lists it, else
to the target that compiles the .cc beside it; a file may include the headers
of its own target and of every target it links, directly or transitively.
Prints one line per violation and exits 1 if there is any.
"""
import os
import re
import sys
from collections import defaultdict

INCLUDE = re.compile(r'^\s*#\s*include\s*"(aerostack/[^"]+)"', re.M)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    manifest = os.path.join(build, "aerostack_layers.txt")
    if not os.path.exists(manifest):
        print(f"error: {manifest} not found (configure with cmake first)", file=sys.stderr)
        return 2
    files = defaultdict(set)  # target -> files
    deps = defaultdict(set)   # target -> direct aerostack deps
    for line in open(manifest):
        kind, *rest = line.split()
        if kind == "S":
            files[rest[0]].add(os.path.normpath(rest[1]))
        elif kind == "L":
            # The installed package's names: aerostack::aerostack is the
            # umbrella aerostack_all, aerostack::STAGE is aerostack_STAGE.
            dep = rest[1]
            if dep == "aerostack::aerostack":
                dep = "aerostack_all"
            elif dep.startswith("aerostack::"):
                dep = "aerostack_" + dep[len("aerostack::"):]
            deps[rest[0]].add(dep)
        elif kind == "T":
            files.setdefault(rest[0], set())

    src = os.path.join(root, "src")
    owner = {}  # header -> target
    problems = []
    for target, listed in sorted(files.items()):
        for f in listed:
            if f.endswith(".h"):
                owner.setdefault(f, target)
    for target, listed in sorted(files.items()):
        for f in listed:
            if f.endswith(".cc") and target.startswith("aerostack_"):
                header = f[:-3] + ".h"
                if os.path.exists(header):
                    owner.setdefault(header, target)

    def closure(target):
        seen, todo = set(), [target]
        while todo:
            t = todo.pop()
            if t in seen:
                continue
            seen.add(t)
            todo.extend(deps.get(t, ()))
        return seen

    def check(path, target, reach, checked):
        if (path, target) in checked:
            return
        checked.add((path, target))
        text = open(path, encoding="utf-8", errors="replace").read()
        for inc in INCLUDE.findall(text):
            header = os.path.normpath(os.path.join(src, inc))
            if not os.path.exists(header):
                continue  # generated or third-party
            own = owner.get(header)
            rel = os.path.relpath(path, root)
            if own is None:
                problems.append(f"{rel}: includes {inc}, which belongs to no target "
                                f"(list it in a library or an aerostack_add_interface)")
            elif own not in reach and header[:-2] + ".cc" not in files.get(target, ()):
                # (A target that compiles a header's .cc, as the Python module
                # compiles the command's option handling, owns it too.)
                problems.append(f"{rel} ({target}): includes {inc} of {own}, "
                                f"which {target} does not link")
            elif own == target or own in reach:
                # A header's own includes are checked against its owner.
                check(header, own, closure(own), checked)

    checked = set()
    for target, listed in sorted(files.items()):
        reach = closure(target)
        for f in sorted(listed):
            if f.endswith((".cc", ".h")) and f.startswith(root + os.sep):
                check(f, target, reach, checked)
    # Headers that no target lists or compiles beside a .cc.
    for dirpath, _, names in os.walk(os.path.join(src, "aerostack")):
        for n in names:
            p = os.path.join(dirpath, n)
            if n.endswith(".h") and p not in owner:
                problems.append(f"{os.path.relpath(p, root)}: belongs to no target")
            elif n.endswith(".h"):
                check(p, owner[p], closure(owner[p]), checked)

    for p in sorted(set(problems)):
        print(p)
    if problems:
        print(f"check_includes: {len(set(problems))} include(s) across stages without a link",
              file=sys.stderr)
        return 1
    print(f"check_includes: {sum(len(v) for v in files.values())} files in {len(files)} targets, "
          "every aerostack include is linked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
