"""The layout shows the architecture: core ← solver, core ← study, cli over both; the study half
(what the Snakefile loads at parse time) never loads DOLFINx; no import cycles."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "src" / "softdrop"
HEAVY = ("dolfinx", "dolfinx_solver", "petsc4py", "ufl", "basix", "gmsh", "mpi4py")
#: half -> halves it must never import (at any level, also inside functions)
FORBIDDEN = {"core": ("study", "solver", "cli"), "solver": ("study", "cli"), "study": ("solver", "cli")}


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, root: Path) -> list[tuple[str, bool]]:
    """(imported softdrop module, at module level?) of one source file."""
    tree = ast.parse(path.read_text())
    top = set()
    for node in tree.body:  # module level, including if/try blocks at module level
        top.update(id(n) for n in ast.walk(node) if not isinstance(node, (ast.FunctionDef, ast.ClassDef)))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        names = [n for n in names if n.split(".")[0] == root.name]
        modules = {module_name(p, root) for p in root.rglob("*.py")}
        out.extend((n, id(node) in top) for n in names if n in modules)
    return out


def graph(root: Path) -> dict[str, list[tuple[str, bool]]]:
    return {module_name(p, root): imports(p, root) for p in root.rglob("*.py")}


def violations(root: Path) -> list[str]:
    """Imports that break :data:`FORBIDDEN`."""
    out = []
    for mod, deps in graph(root).items():
        half = mod.split(".")[1] if mod.count(".") else ""
        for dep, _ in deps:
            target = dep.split(".")[1] if dep.count(".") else ""
            if target in FORBIDDEN.get(half, ()):
                out.append(f"{mod} imports {dep}")
    return out


def cycles(root: Path) -> list[list[str]]:
    """Cycles of module-level imports (importing a.b.c imports the packages a and a.b too)."""
    edges: dict[str, set[str]] = {}
    for mod, deps in graph(root).items():
        for dep, top in deps:
            if top:
                parts = dep.split(".")
                edges.setdefault(mod, set()).update(".".join(parts[:i]) for i in range(2, len(parts) + 1))
    found, state = [], {}

    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if nxt == node or state.get(nxt) == 2:
                continue
            if state.get(nxt) == 1:
                found.append(stack[stack.index(nxt):] + [nxt])
            else:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [node])
    return found


def test_no_half_imports_another_it_must_not():
    assert violations(PACKAGE) == []


def test_no_import_cycles():
    assert cycles(PACKAGE) == []


def test_the_checks_can_fail(tmp_path):
    pkg = tmp_path / "softdrop"
    for sub in ("core", "study", "solver"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "core" / "a.py").write_text("from softdrop.core import b\n")
    (pkg / "core" / "b.py").write_text("import softdrop.core.a\n")
    (pkg / "study" / "c.py").write_text("def f():\n    from softdrop.solver import d\n")
    (pkg / "solver" / "d.py").write_text("")
    assert violations(pkg) == ["softdrop.study.c imports softdrop.solver", "softdrop.study.c imports softdrop.solver.d"]
    assert cycles(pkg) and {"softdrop.core.a", "softdrop.core.b"} <= set(cycles(pkg)[0])


def parse_time_modules() -> list[str]:
    """The softdrop modules the Snakefile and its rule files import, and every study/core module."""
    text = "\n".join(p.read_text() for p in [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))])
    named = re.findall(r"^\s*(?:from|import)\s+(softdrop[\w.]*)", text, re.M)
    assert "softdrop.study" in named or "softdrop.study.config" in named, named  # the pattern still matches
    halves = [module_name(p, PACKAGE) for half in ("study", "core") for p in (PACKAGE / half).rglob("*.py")]
    return sorted({*named, *halves})


def test_the_study_half_loads_no_dolfinx():
    modules = parse_time_modules()
    code = ("import importlib, sys\n"
            f"for m in {modules!r}: importlib.import_module(m)\n"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {HEAVY!r}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", f"importing {modules} loads {out}"


def test_the_solver_half_does_load_dolfinx():
    """The check above can see DOLFINx when it is loaded."""
    code = "import sys, softdrop.solver.model; print('dolfinx' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "True"


def test_every_form_is_compiled_with_the_solver_jit_policy():
    """Forms and expressions go through softdrop.solver.jit (its sweep of claims left in the JIT
    cache by killed processes, tests/test_jit.py); a raw fem.form / fem.Expression fails here."""
    raw = re.compile(r"\bfem\.(form|Expression)\(")
    offenders = [f"{p.relative_to(REPO)}:{i}" for p in sorted((REPO / "src" / "softdrop").rglob("*.py"))
                 if p.name != "jit.py" for i, line in enumerate(p.read_text().splitlines(), 1) if raw.search(line)]
    assert not offenders, f"use softdrop.solver.jit.form/expression: {offenders}"
    from softdrop.solver import jit
    from dolfinx.jit import get_options

    assert get_options(jit.JIT_OPTIONS)["timeout"] == jit.JIT_TIMEOUT >= 60
