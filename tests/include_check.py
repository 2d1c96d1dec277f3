#!/usr/bin/python3
"""Every include resolves in the source tree itself (README "Layout"): "herd/<lib>/x.h" is <lib>/include/herd/<lib>/x.h,
a root-relative include ("maps/distance_field.h", "tests/...") is that file, and no public header includes a private
one (an installed header would not compile). Prints each broken include and exits 1 if there is any.
Usage: tests/include_check.py SOURCE_DIR"""
import os, re, sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
LIBS = ("core", "control", "maps", "planning", "mission", "render")
GENERATED = {"herd/render/view_assets.h"}  # made by the build (render/CMakeLists.txt)
include = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
bad = []
for d, dirs, files in os.walk(root):
    rel_d = os.path.relpath(d, root)
    dirs[:] = [x for x in dirs if not (rel_d == "." and (x.startswith("build") or x.startswith(".")))]
    for f in files:
        if not f.endswith((".h", ".cc", ".cpp", ".hpp", ".in")):
            continue
        path = os.path.join(d, f)
        rel = os.path.relpath(path, root)
        public = "/include/herd/" in "/" + rel
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        for inc in include.findall(text):
            if inc in GENERATED:
                continue
            parts = inc.split("/")
            if parts[0] == "herd" and len(parts) > 2 and parts[1] in LIBS:
                target = os.path.join(root, parts[1], "include", inc)
                if not os.path.isfile(target):
                    bad.append(f"{rel}: \"{inc}\" is not {parts[1]}/include/{inc}")
            elif os.path.isfile(os.path.join(d, inc)):
                if public:
                    bad.append(f"{rel}: public header includes \"{inc}\" beside it (not installed)")
            elif os.path.isfile(os.path.join(root, inc)):
                if public:
                    bad.append(f"{rel}: public header includes the private header \"{inc}\"")
            else:
                bad.append(f"{rel}: \"{inc}\" resolves nowhere in the source tree")
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
