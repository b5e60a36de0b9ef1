#!/usr/bin/env python3
"""The include graph of the tree, outside tests/ and bench/: no two modules (a header and its
source) include each other, directly or through others; and each folder includes only the
folders below it in the layering README's "Source layout" describes:

  common < {printers, scene} < {pipeline, formats} < jobs < preview < reports < cmd

(printers and scene, pipeline and formats do not include each other). Prints every offending include and exits 1;
exits 0 with a one-line summary otherwise."""
import collections, os, re, sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
LAYER = {"common": 0, "printers": 1, "scene": 1, "pipeline": 2, "formats": 2, "jobs": 3, "preview": 4,
         "reports": 5, "cmd": 6}
files = []
for folder in LAYER:
    for name in sorted(os.listdir(os.path.join(root, folder))):
        if name.endswith((".h", ".cpp")):
            files.append(folder + "/" + name)
module = lambda f: os.path.splitext(f)[0]
edges = collections.defaultdict(set)
problems = []
for f in files:
    for number, line in enumerate(open(os.path.join(root, f)), 1):
        m = re.match(r'#include "([^"]+)"', line)
        if not m or m.group(1).split("/")[0] not in LAYER:
            continue
        target = m.group(1)
        a, b = module(f), module(target)
        if a != b:
            edges[a].add(b)
        fa, fb = f.split("/")[0], target.split("/")[0]
        if fa != fb and LAYER[fb] >= LAYER[fa]:
            problems.append(f"{f}:{number}: {fa}/ includes {target}, which is not below it")
# Cycles between modules: depth-first search for a back edge.
state, path = {}, []
def visit(v):
    state[v] = 1
    path.append(v)
    for w in sorted(edges[v]):
        if state.get(w) == 1:
            problems.append("include cycle: " + " -> ".join(path[path.index(w):] + [w]))
        elif w not in state:
            visit(w)
    path.pop()
    state[v] = 2
sys.setrecursionlimit(10000)
for v in sorted(edges):
    if v not in state:
        visit(v)
for p in problems:
    print(p)
if problems:
    sys.exit(1)
print(f"layering: {len(files)} files, {sum(len(v) for v in edges.values())} module includes, "
      "no cycle, every folder includes only those below it")
