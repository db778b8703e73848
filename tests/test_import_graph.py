"""Tier 1: the packages form floors. Every import (at module level or inside a function) goes
to a lower floor or stays in its package, ``base`` imports no other package, and no two
modules import each other, directly or round a circle. Read from the source with ``ast``."""
import ast
import os

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# lowest floor first; a package may import its own floor's other packages only if listed here
FLOORS = [("base",), ("barrier_builders", "coupling", "fluid"), ("sim",), ("studies",),
          ("bench", "yade_scripts")]
FLOOR_OF = {pkg: k for k, floor in enumerate(FLOORS) for pkg in floor}


def modules():
    """{dotted module name: path} of every product module."""
    out = {}
    for pkg in FLOOR_OF:
        for folder, dirs, files in os.walk(os.path.join(REPO, pkg)):
            dirs[:] = [d for d in dirs if not d.startswith(("results", "reference", "__"))]
            for f in files:
                if f.endswith(".py"):
                    rel = os.path.relpath(os.path.join(folder, f), REPO)[:-3].replace(os.sep, ".")
                    out[rel[:-len(".__init__")] if rel.endswith(".__init__") else rel] = os.path.join(folder, f)
    return out


def imports_of(name, path, known):
    """The project modules that module ``name`` imports anywhere in its source."""
    is_pkg = path.endswith("__init__.py")
    package = name if is_pkg else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(open(path).read(), path)):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1])
                mod = f"{base}.{node.module}" if node.module else base
            else:
                mod = node.module
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


def graph():
    known = modules()
    return {name: imports_of(name, path, known) for name, path in known.items()}


def cycles(edges):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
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

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_graph_is_read():
    """The reader sees the imports it must: a check that finds nothing checks nothing."""
    g = graph()
    assert "base.validate" in g["base.scene"]
    assert "base.validate" in g["sim.packing"]          # from base.validate import ...
    assert "sim.reporters" in g["sim.build"]            # from . import reporters as rep
    assert any(m.startswith("coupling") for m in g["sim.engines.coupling"])


def test_imports_go_down_the_floors():
    bad = [f"{a} -> {b}" for a, targets in graph().items() for b in sorted(targets)
           if a.split(".")[0] != b.split(".")[0]
           and FLOOR_OF[b.split(".")[0]] >= FLOOR_OF[a.split(".")[0]]]
    assert not bad, "imports that do not go down a floor:\n" + "\n".join(bad)


def test_no_module_import_cycle():
    found = cycles(graph())
    assert not found, "modules that import each other: " + "; ".join(" <-> ".join(c) for c in found)


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize("family", ["DRAG_LAWS", "POROSITY_METHODS", "BUOYANCY_MODELS"])
def test_every_coupling_family_has_a_null_member(family):
    from base import families
    assert "none" in getattr(families, family)
