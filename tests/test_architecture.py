"""The layers of ARCHITECTURE.md hold: every import in src/levdrop goes downhill, no cycles,
and the configuration has one home each (profiles as data, tolerances in one file)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "levdrop"
BASE = {
    "scene",
    "errors",
    "io",
    "timing",
    "threads",
    "geometry",
    "metrics",
    "export",
    "rundir",
    "schemas",
    "__init__",
}
# layer of each top-level part -> the parts it must never import (ARCHITECTURE.md)
NEVER = {
    "base": {"acoustics", "fluid", "coupling", "validation", "figures", "pipeline", "commands", "cli"},
    "acoustics": {"fluid", "coupling", "validation", "figures", "pipeline", "commands", "cli"},
    "fluid": {"acoustics", "coupling", "validation", "figures", "pipeline", "commands", "cli"},
    "coupling": {"validation", "figures", "pipeline", "commands", "cli"},
    "equilibrium": {"fluid", "coupling", "validation", "figures", "pipeline", "commands", "cli"},
    "validation": {"figures", "pipeline", "commands", "cli"},
    "figures": {"pipeline", "commands", "cli"},
    "commands": {"pipeline", "figures"},
    "limits": {"pipeline", "figures"},
    "cli": {"pipeline", "figures"},
    "pipeline": {"cli"},
}


def _part(module: str) -> str:
    """levdrop.fluid.step -> fluid; levdrop.io -> base."""
    top = module.split(".")[1] if "." in module else "__init__"
    return "base" if top in BASE else top


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(module: str, path: Path) -> set[str]:
    """levdrop modules imported anywhere in the file (top level and inside functions)."""
    tree = ast.parse(path.read_text())
    pkg = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("levdrop")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("levdrop"):
                found.add(target)
                found |= {f"{target}.{a.name}" for a in node.names}
    mods = _modules()
    return {m for m in found if m in mods}


def test_every_import_goes_downhill():
    bad = []
    for module, path in _modules().items():
        part = _part(module)
        for target in _imports(module, path):
            tpart = _part(target)
            if tpart in NEVER.get(part, set()):
                bad.append(f"{module} imports {target} ({part} must not import {tpart})")
    assert not bad, "\n".join(bad)


def test_no_import_cycles_between_modules():
    """Top-level imports only (a function-level import is how a late, optional dependency is
    written; it cannot make an import cycle at load time)."""
    mods = _modules()
    graph = {}
    for module, path in mods.items():
        tree = ast.parse(path.read_text())
        pkg = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        deps = set()
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
                cands = [target] + [f"{target}.{a.name}" for a in node.names]
                deps |= {c for c in cands if c in mods and c != module}
        graph[module] = deps
    state: dict[str, int] = {}

    def visit(m, stack):
        state[m] = 1
        for d in graph[m]:
            if d == m.rsplit(".", 1)[0]:
                continue  # a module importing its own package's __init__ helpers
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack + [m, d]))
            if d not in state:
                visit(d, stack + [m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])


def test_profiles_are_data_validated_by_their_schema():
    """Each profile the pipeline accepts is a file that validates; no Python module keeps a
    profile table (the five places of issue 13 are now one)."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "profile.schema.yaml").read_text())
    names = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())["properties"][
        "profile"
    ]["enum"]
    for name in names:
        jsonschema.validate(
            yaml.safe_load((ROOT / "config" / "profiles" / f"{name}.yaml").read_text()), schema
        )
    tables = [p for p in PKG.rglob("*.py") if re.search(r"^\s*\w*PROFILES\s*[:=]", p.read_text(), flags=re.M)]
    assert not tables, f"profile tables in Python: {tables}"


def test_a_number_written_without_a_dot_is_refused_by_the_profile_schema():
    """YAML 1.1 reads 7e-3 as the string '7e-3': the schema must refuse it, not pass it on."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "profile.schema.yaml").read_text())
    prof = yaml.safe_load((ROOT / "config" / "profiles" / "ci.yaml").read_text())
    prof["crosscheck"]["dpsm_spacings"] = yaml.safe_load("[7e-3]")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(prof, schema)


def test_no_tolerance_band_is_hard_coded_in_the_package():
    """The cross-check's acceptance tolerances come from data/reference/tolerances.yaml."""
    src = "\n".join(p.read_text() for p in PKG.rglob("*.py"))
    assert not re.search(r"^\s*TOL_\w+\s*=", src, flags=re.M)


def _slow_tests() -> set[str]:
    """file::function of every test marked slow (a decorator, or the module's pytestmark)."""
    found = set()
    for path in sorted((ROOT / "tests").glob("test_*.py")):
        tree = ast.parse(path.read_text())
        module_slow = any(
            isinstance(n, ast.Assign)
            and any(isinstance(t, ast.Name) and t.id == "pytestmark" for t in n.targets)
            and "slow" in ast.unparse(n.value)
            for n in tree.body
        )
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                marks = [ast.unparse(d) for d in node.decorator_list]
                if module_slow or any(m.endswith("mark.slow") for m in marks):
                    found.add(f"tests/{path.name}::{node.name}")
    return found


def test_every_slow_test_is_run_by_the_pipeline():
    """A test marked slow is deselected by default (pyproject.toml) and run only by the
    pipeline's stability rule (README, "Tests"): one outside that rule would run nowhere."""
    rule = (ROOT / "workflow" / "rules" / "stability.smk").read_text()
    targets = set(re.findall(r"tests/test_\w+\.py(?:::\w+)?", rule))
    outside = sorted(t for t in _slow_tests() if t not in targets and t.split("::")[0] not in targets)
    assert _slow_tests() and not outside, outside
