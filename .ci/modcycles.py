#!/usr/bin/env python3
# The layout rule "no import circles" (docs/ARCHITECTURE.md, code map), checked by .ci/run on
# every crate of the workspace.
"""Module graph of a Rust library's src/ built from its paths: `crate::...`,
`super::...`, `self::...` (in `use` lines and inline, with `{...}` groups expanded)
and `child::...` for a child declared with `mod child;`. One node per file; an inline
`mod tests { ... }` at the end of a file belongs to that file (its `super` is the
file). Binaries (main.rs, bin/) are left out: they reach the library by its name.
Reports every cycle (strongly connected component of more than one module).

usage: modcycles.py SRC_DIR [--edges]
"""
import os
import re
import sys

src = sys.argv[1].rstrip("/")
show_edges = "--edges" in sys.argv

modules = {}  # module path (tuple; the root is ()) -> file
for root, _, files in os.walk(src):
    for f in files:
        if not f.endswith(".rs"):
            continue
        p = os.path.join(root, f)
        rel = os.path.relpath(p, src)
        if rel.startswith("bin" + os.sep) or rel == "main.rs":
            continue
        parts = rel[:-3].split(os.sep)
        if parts[-1] in ("mod", "lib"):
            parts = parts[:-1]
        modules[tuple(parts)] = p


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"'(?:\\.|[^'\\])'", "' '", text)  # char literals
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)  # string literals
    text = re.sub(r"\bpub\s*\([^)]*\)", "pub", text)  # pub(crate), pub(super): no path
    return "\n".join(line.split("//")[0] for line in text.splitlines())


def resolve(segs):
    """The longest prefix of `segs` that is a module file."""
    segs = tuple(segs)
    for n in range(len(segs), -1, -1):
        if segs[:n] in modules:
            return segs[:n]
    return ()


def scan(mod, here, text, edges):
    """Edges of the code `text` of file `mod`, whose `self` is `here`."""
    for m in re.finditer(r"\b(crate|super|self)\b((?:::\w+)*)(::\{[^;]*?\}(?:\s*\})*)?", text):
        head, tail, group = m.group(1), m.group(2), m.group(3)
        segs = [s for s in tail.split("::") if s]
        if head == "crate":
            base = ()
        elif head == "self":
            base = here
        else:
            base = here[:-1]
            while segs and segs[0] == "super":
                base, segs = base[:-1], segs[1:]
        paths = [segs]
        if group:
            for item in re.findall(r"\w+(?:::\w+)*", group):
                paths.append(segs + item.split("::"))
        for p in paths:
            r = resolve(tuple(base) + tuple(p))
            if r != mod:
                edges[mod].add(r)


edges = {m: set() for m in modules}
for mod, path in modules.items():
    text = strip_comments(open(path).read())
    inline = re.search(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{", text, flags=re.M)
    if inline:
        scan(mod, mod, text[: inline.start()], edges)
        scan(mod, mod + ("<inline>",), text[inline.start():], edges)
    else:
        scan(mod, mod, text, edges)
    declared = re.findall(
        r"^\s*(?:#\[[^\]]*\]\s*)*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", text, flags=re.M
    )
    for child in declared:
        c = mod + (child,)
        if c in modules and re.search(r"(?<![:\w])" + child + r"::", text):
            edges[mod].add(c)

# Tarjan's strongly connected components.
sys.setrecursionlimit(10000)
index, low, onstack, stack, sccs = {}, {}, set(), [], []


def strong(v):
    index[v] = low[v] = len(index)
    stack.append(v)
    onstack.add(v)
    for w in sorted(edges[v]):
        if w not in index:
            strong(w)
            low[v] = min(low[v], low[w])
        elif w in onstack:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop()
            onstack.discard(w)
            comp.append(w)
            if w == v:
                break
        sccs.append(comp)


for v in sorted(modules):
    if v not in index:
        strong(v)


def name(m):
    return "crate" + "".join("::" + s for s in m)


print(f"{len(modules)} modules, {sum(len(e) for e in edges.values())} edges")
if show_edges:
    for m in sorted(edges):
        for t in sorted(edges[m]):
            print(f"  {name(m)} -> {name(t)}")
cycles = [sorted(c) for c in sccs if len(c) > 1]
if not cycles:
    print("no import cycles")
    sys.exit(0)
for c in cycles:
    print("cycle: " + ", ".join(name(m) for m in c))
    for m in c:
        for t in sorted(edges[m]):
            if t in c:
                print(f"    {name(m)} -> {name(t)}")
sys.exit(1)
