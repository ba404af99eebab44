#!/usr/bin/env python3
"""Import cycles between the files of each crate.

Every path a file names (`use` items and inline `crate::`, `super::`, `self::` or child-module
paths) is resolved to the file that defines it, following `pub use` re-exports. A cycle in
that graph is printed and the exit status is 1. Test modules (`#[cfg(test)] mod tests`) are left
out: they may use what they test.

    python3 tools/module_cycles.py [workspace root]
"""
import pathlib
import re
import sys

USE = re.compile(r"\buse\s+([^;]+);")
INLINE = re.compile(r"\b(crate|super|self)((?:::\w+)+)")
DEF = re.compile(r"\bpub(?:\([^)]*\))?\s+(?:struct|enum|fn|const|static|type|trait|mod)\s+(\w+)")
MOD = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", re.M)


def strip(text):
    text = re.sub(r"//[^\n]*", "", text)
    cut = re.search(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text)
    return text[: cut.start()] if cut else text


def expand(tree):
    """`a::{b, c::{d, e}}` → [[a, b], [a, c, d], [a, c, e]]."""
    tree = re.sub(r"\s+", "", re.sub(r"\s+as\s+\w+", "", tree))
    i = tree.find("{")
    if i < 0:
        return [[p for p in tree.split("::") if p and p != "*"]]
    head = [p for p in tree[:i].split("::") if p]
    inner, depth, parts, cur = tree[i + 1 : tree.rfind("}")], 0, [], ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    parts.append(cur)
    out = []
    for p in parts:
        if p and p != "self":
            out += [head + t for t in expand(p)]
        elif p == "self":
            out.append(head)
    return out


def crate_graph(src):
    files = {}
    for f in src.rglob("*.rs"):
        parts = list(f.relative_to(src).with_suffix("").parts)
        if parts[-1] in ("mod", "lib", "main"):
            parts = parts[:-1]
        files[tuple(parts)] = f
    texts = {m: strip(f.read_text()) for m, f in files.items()}
    children = {m: set(MOD.findall(t)) for m, t in texts.items()}
    is_dir = {m: files[m].name in ("mod.rs", "lib.rs", "main.rs") for m in files}

    def absolute(mod, path):
        if not path:
            return None
        head, rest = path[0], path[1:]
        if head == "crate":
            return rest
        if head == "self":
            return list(mod) + rest
        if head == "super":
            base = list(mod)[:-1]
            while rest and rest[0] == "super":
                base, rest = base[:-1], rest[1:]
            return base + rest
        if head in children[mod]:
            return list(mod) + path
        return None  # an external crate or a std path

    reexports = {m: {} for m in files}
    private = {m: {} for m in files}
    globs = {m: [] for m in files}
    for m, t in texts.items():
        for tree in re.findall(r"(?<!pub )\buse\s+([^;]+);", t):
            for path in expand(tree):
                a = absolute(m, path)
                if a and not tree.rstrip().endswith("*"):
                    private[m][path[-1]] = a
        for tree in re.findall(r"\bpub(?:\([^)]*\))?\s+use\s+([^;]+);", t):
            for path in expand(tree):
                a = absolute(m, path)
                if a and tree.rstrip().endswith("*"):
                    globs[m].append(tuple(a))
                elif a:
                    reexports[m][path[-1]] = a
    defined = {m: set(DEF.findall(t)) for m, t in texts.items()}

    def resolve(path, seen=0):
        for n in range(len(path), -1, -1):
            mod = tuple(path[:n])
            if mod in files:
                item = path[n] if n < len(path) else None
                if item in reexports[mod] and seen < 8:
                    return resolve(reexports[mod][item], seen + 1)
                if item in private[mod] and item not in defined[mod] and seen < 8:
                    return resolve(private[mod][item], seen + 1)
                for g in globs[mod]:
                    if g in files and item not in defined[mod] and item in defined[g]:
                        return g
                return mod
        return None

    edges = {m: set() for m in files}
    for m, t in texts.items():
        paths = [p for tree in USE.findall(t) for p in expand(tree)]
        paths += [[h] + r.split("::")[1:] for h, r in INLINE.findall(t)]
        for child in children[m]:
            paths += [[child] + r.split("::")[1:] for r in re.findall(rf"(?<![\w:]){child}((?:::\w+)+)", t)]
        for path in paths:
            a = absolute(m, path)
            target = resolve(a) if a is not None else None
            if target is not None and target != m:
                edges[m].add(target)
    return edges


def cycles(edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in edges:
        if v not in index:
            visit(v)
    return out


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    found = 0
    for src in sorted(root.glob("crates/*/src")):
        for comp in cycles(crate_graph(src)):
            found += 1
            names = ", ".join("::".join(p) or "(crate root)" for p in comp)
            print(f"{src.parent.name}: import cycle between {names}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
