#!/usr/bin/env python3
"""The layers of rig/: a folder includes only folders of its own layer or below, and the folders
form no cycle. docs/architecture.md draws the same diagram.

    tests/tools/check_layers.py [REPO]        exit 0: clean; 1: an include climbs a layer or
                                              closes a cycle (each printed as file:line)

Every `#include "rig/<folder>/..."` of rig/ (the Arduino firmware excepted: it includes nothing of
the host) is an edge from the including file's folder to <folder>. A layer's number is its height:
an edge may go to the same height or lower. The folders' edges, climbing or not, must form no
cycle (within one height no climb forbids one, so this is checked on its own). KNOWN lists the
edges that climb and are still to be cut, as (file, included header); it is empty since issue 16's
cuts, and an entry that no longer occurs is an error too, so the list can only shrink.
"""
import os
import re
import sys

# Bottom to top. A folder not listed is an error (a new folder needs its place here).
LAYERS = [
    ["io", "env", "devices"],             # files, sites, device decoders: no rig include
    ["kinematics"],                       # motion profiles and trajectories
    ["calibration", "scenario"],          # the model: what a run is asked to do
    ["run"],                              # the rig interface, a run's data, the stop request
    ["scoring"],                          # a run's data against its truth
    ["record"],                           # the run record and the campaign manifest, typed
    ["runner"],                           # a scenario on a rig, into its run folder
    ["tables", "sim", "serial"],          # the rigs and the physics they need
    ["rigs"],                             # the rig factory: the one place that knows every rig
    ["emulator"],                         # the firmware emulator (its own target)
    ["campaign", "results", "replay"],
    ["report"],
    ["analysis"],                         # analyses of logs: calibration inputs, Allan, SHM
    ["commands"],                         # the `rig` command (and rig/main.cpp, the top)
]
TOP = "(top)"  # files directly in rig/

KNOWN = set()  # (file, included header): none left; a new climb is cut, not listed

INCLUDE = re.compile(r'^\s*#\s*include\s+"rig/([^/"]+)/([^"]+)"')


def height_of():
    h = {}
    for i, layer in enumerate(LAYERS):
        for f in layer:
            h[f] = i
    h[TOP] = len(LAYERS)
    return h


def edges(repo):
    out = []  # (from_folder, to_folder, file, line, header)
    rig = os.path.join(repo, "rig")
    for root, dirs, files in os.walk(rig):
        rel = os.path.relpath(root, rig)
        if rel.split(os.sep)[0] == "firmware":
            continue
        for name in sorted(files):
            if not name.endswith((".h", ".cpp")):
                continue
            path = os.path.join(root, name)
            folder = TOP if rel == "." else rel.split(os.sep)[0]
            with open(path, encoding="utf-8", errors="replace") as f:
                for n, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if m and m.group(1) != folder:
                        out.append((folder, m.group(1), os.path.relpath(path, repo), n,
                                    f"rig/{m.group(1)}/{m.group(2)}"))
    return out


def cycles(graph):
    """Strongly connected components with more than one folder (Tarjan)."""
    index, low, stack, on, result, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                result.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return result


def main():
    repo = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    height = height_of()
    problems, seen_known, graph = [], set(), {}
    for src, dst, path, line, header in edges(repo):
        for folder in (src, dst):
            if folder not in height:
                problems.append(f"{path}:{line}: folder rig/{folder}/ has no layer in tests/tools/check_layers.py")
        if src not in height or dst not in height:
            continue
        graph.setdefault(src, set()).add(dst)
        if height[dst] > height[src]:
            if (path, header) in KNOWN:
                seen_known.add((path, header))
            else:
                problems.append(f"{path}:{line}: rig/{src}/ (layer {height[src]}) includes \"{header}\" "
                                f"(rig/{dst}/, layer {height[dst]}): an include may not climb a layer")
    for entry in sorted(set(KNOWN) - seen_known):
        problems.append(f"{entry[0]}: no longer includes \"{entry[1]}\": take it off KNOWN in tests/tools/check_layers.py")
    # Cycles over every edge, climbing ones included: within one height no climb forbids them.
    for comp in cycles(graph):
        problems.append("the folders " + ", ".join(f"rig/{c}/" for c in comp) + " include each other in a cycle")
    for p in problems:
        print(p)
    known_left = len(KNOWN)
    print(f"check_layers: {len(problems)} problem(s); {known_left} known climbing include(s) still to cut",
          file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
