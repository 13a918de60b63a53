#!/usr/bin/env python3
"""The style rule for non-module translation units (tests, benches, the CLI commands, examples): every
#include comes before the first `import`, counting what local headers ("...") pull in, because a
header with imports placed before another header's std includes breaks it silently.
Usage: python3 scripts/check_include_order.py (from anywhere); exit 1 and one line per offender."""
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SCANNED = ("tests", "bench", "learners", "examples")
LOCAL = re.compile(r'\s*#\s*include\s+"([^"]+)"')
SYSTEM = re.compile(r"\s*#\s*include\s+<")
IMPORT = re.compile(r"\s*(export\s+)?import\s+[\w.:]+\s*;")
MODULE_UNIT = re.compile(r"^\s*(export\s+)?module\s+[\w.:]+\s*;", re.M)


def directives(path, seen):
    """(kind, file) for every include and import in the order the compiler sees them."""
    if path in seen:
        return []
    seen.add(path)
    out = []
    with open(path, errors="replace") as f:
        for line in f:
            m = LOCAL.match(line)
            if m:
                out.append(("include", path))
                header = os.path.normpath(os.path.join(os.path.dirname(path), m.group(1)))
                if os.path.exists(header):
                    out += directives(header, seen)
            elif SYSTEM.match(line):
                out.append(("include", path))
            elif IMPORT.match(line):
                out.append(("import", path))
    return out


def main():
    bad = 0
    for top in SCANNED:
        for dirpath, _, files in os.walk(os.path.join(ROOT, top)):
            for name in sorted(files):
                if not name.endswith(".cpp"):
                    continue
                path = os.path.join(dirpath, name)
                with open(path, errors="replace") as f:
                    if MODULE_UNIT.search(f.read()):
                        continue  # module units keep their headers in the global module fragment
                seen_import = False
                for kind, where in directives(path, set()):
                    if kind == "import":
                        seen_import = True
                    elif seen_import:
                        print(f"include order: {os.path.relpath(path, ROOT)}: an #include (in "
                              f"{os.path.relpath(where, ROOT)}) comes after the first import")
                        bad += 1
                        break
    if bad == 0:
        print("include order: ok")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
