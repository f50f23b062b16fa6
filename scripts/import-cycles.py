#!/usr/bin/env python3
"""Import cycles between the top-level modules of each crate of the workspace.

    python3 scripts/import-cycles.py [CRATE_SRC_DIR ...]   (default: every crates/*/src and src)

A top-level module is a file or folder directly under src/ (lib.rs and main.rs are the crate
root and not counted). Module A uses module B when code of A (doc comments and `//` comments
left out) names `crate::B` or `super::B` from A's top level, or `use crate::{.., B, ..}`.
Prints each crate's module graph edges and every cycle (a strongly connected component of
more than one module); exits 1 if any crate has one.
"""
import pathlib
import re
import sys


def modules(src):
    mods = {}
    for p in src.iterdir():
        if p.suffix == ".rs" and p.stem not in ("lib", "main"):
            mods[p.stem] = [p]
        elif p.is_dir():
            mods[p.name] = sorted(p.rglob("*.rs"))
    return mods


def code(text):
    out = []
    for line in text.splitlines():
        s = line.split("//", 1)[0] if "//" in line else line
        out.append(s)
    return "\n".join(out)


def edges(src):
    mods = modules(src)
    graph = {m: set() for m in mods}
    for m, files in mods.items():
        for f in files:
            t = code(f.read_text())
            for b in mods:
                if b == m:
                    continue
                pat = r"crate::%s\b|crate::\{[^}]*\b%s\b" % (b, b)
                # `super::B` reaches a sibling only from a file directly under src/.
                if f.parent == src:
                    pat += r"|super::%s\b" % b
                if re.search(pat, t):
                    graph[m].add(b)
    return graph


def sccs(graph):
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
            out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return [c for c in out if len(c) > 1]


def main():
    root = pathlib.Path(__file__).resolve().parent.parent
    dirs = [pathlib.Path(a) for a in sys.argv[1:]] or sorted(root.glob("crates/*/src")) + [root / "src"]
    bad = False
    for src in dirs:
        g = edges(src)
        cyc = sccs(g)
        name = src.parent.name if src.name == "src" else str(src)
        print(f"{name}: {len(g)} modules, {sum(len(v) for v in g.values())} edges, "
              + ("no cycle" if not cyc else "cycles: " + "; ".join(" <-> ".join(c) for c in cyc)))
        bad |= bool(cyc)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
