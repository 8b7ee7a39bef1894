"""Imports inside rtedit go down its layers and no two packages import each other.

Every module is parsed with ``ast`` (nothing is imported), so the check also
covers imports inside functions, where the GUI and GPU are reached lazily.
``LAYERS`` is the one table of the layers (docs/STYLE.md, "The shape of the
house"); a new package is added to it in its place.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

# Bottom first: a module may import its own layer and the layers below it.
LAYERS = ("errors", "motion", "io", "face", "particles", "synth", "decompose", "analysis", "edit", "pipeline",
          "render", "app", "batch", "cli")

PACKAGE = Path(__file__).resolve().parent.parent / "rtedit"


def module_files(root: Path) -> dict[str, Path]:
    """Every module of the package at ``root``, by dotted name (``pkg.sub`` for ``pkg/sub/__init__.py``)."""
    files = {}
    for path in sorted(root.rglob("*.py")):
        parts = (root.name, *path.relative_to(root).with_suffix("").parts)
        files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return files


def imports(name: str, path: Path, known: set[str]) -> list[tuple[str, int]]:
    """The package's own modules that module ``name`` imports, with the line of each import.

    ``from a import b`` counts as importing ``a.b`` when that is a module;
    relative imports are resolved against the module's package.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    top = name.split(".")[0]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0]
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                found.append((sub if sub in known else module, node.lineno))
    return sorted({(m, line) for m, line in found if m.split(".")[0] == top}, key=lambda x: (x[1], x[0]))


def import_graph(root: Path) -> dict[str, list[tuple[str, int]]]:
    """For each module of the package at ``root``, the package's modules it imports and where."""
    files = module_files(root)
    return {name: imports(name, path, set(files)) for name, path in files.items()}


def layer(module: str) -> str | None:
    """The layer of a module, or None for a free module at the package top (``__init__``, ``__main__``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


def unlisted_packages(root: Path) -> list[str]:
    """Subpackages of the package at ``root`` that ``LAYERS`` does not place."""
    return sorted(f"{root.name}.{p.parent.name}" for p in root.glob("*/__init__.py") if p.parent.name not in LAYERS)


def upward_imports(graph: dict[str, list[tuple[str, int]]]) -> list[str]:
    """One line per import that goes up the layers."""
    problems = []
    for name, deps in graph.items():
        for dep, line in deps:
            a, b = layer(name), layer(dep)
            if a is not None and b is not None and LAYERS.index(b) > LAYERS.index(a):
                problems.append(f"{name}:{line} imports {dep} ({a} -> {b}, up the layers)")
    return problems


def package_cycles(graph: dict[str, list[tuple[str, int]]]) -> list[str]:
    """One line per cycle between the package's subpackages, each step named by one import that makes it."""
    edges: dict[str, dict[str, str]] = {}
    for name, deps in graph.items():
        for dep, line in deps:
            a, b = name.split(".")[1:2], dep.split(".")[1:2]
            if a and b and a != b:
                edges.setdefault(a[0], {}).setdefault(b[0], f"{name}:{line} imports {dep}")
    cycles = set()

    def visit(node: str, path: list[str]) -> None:
        for nxt in edges.get(node, {}):
            if nxt in path:
                loop = path[path.index(nxt):]
                start = loop.index(min(loop))
                cycles.add(tuple(loop[start:] + loop[:start]))
            else:
                visit(nxt, path + [nxt])

    for node in sorted(edges):
        visit(node, [node])
    lines = []
    for loop in sorted(cycles):
        steps = [edges[a][b] for a, b in zip(loop, loop[1:] + loop[:1])]
        lines.append(" -> ".join(loop + loop[:1]) + ": " + "; ".join(steps))
    return lines


@pytest.fixture(scope="module")
def graph():
    return import_graph(PACKAGE)


def test_every_package_has_a_layer():
    assert unlisted_packages(PACKAGE) == [], "add them to LAYERS"


def test_imports_go_down_the_layers(graph):
    problems = upward_imports(graph)
    assert not problems, "\n".join(problems)


def test_no_two_packages_import_each_other(graph):
    cycles = package_cycles(graph)
    assert not cycles, "\n".join(cycles)


def test_the_checks_find_an_upward_import_a_cycle_and_an_unlisted_package(tmp_path):
    root = tmp_path / "pkg"
    for folder, text in {"motion": "from ..io import reader\n", "io": "import pkg.motion.model\n",
                         "extra": "", "synth": "from pkg.extra import thing\nfrom . import gait\n"}.items():
        (root / folder).mkdir(parents=True)
        (root / folder / "__init__.py").write_text(text)
    (root / "__init__.py").write_text("from pkg import cli\n")
    (root / "cli.py").write_text("def main():\n    import pkg.io\n")
    (root / "io" / "reader.py").write_text("")
    (root / "motion" / "model.py").write_text("")
    (root / "synth" / "gait.py").write_text("from pkg.motion import model\n")
    g = import_graph(root)
    assert g["pkg.motion"] == [("pkg.io.reader", 1)]
    assert g["pkg.synth"] == [("pkg.extra", 1), ("pkg.synth.gait", 2)]
    assert g["pkg.cli"] == [("pkg.io", 2)]
    assert upward_imports(g) == ["pkg.motion:1 imports pkg.io.reader (motion -> io, up the layers)"]
    assert unlisted_packages(root) == ["pkg.extra"]
    assert package_cycles(g) == ["io -> motion -> io: pkg.io:1 imports pkg.motion.model; "
                                 "pkg.motion:1 imports pkg.io.reader"]
