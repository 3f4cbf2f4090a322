"""Imports run down the house only: schemas (the case and its rules) below solver (set-up,
device, physics, run) below service (the API and workers); validate and tests sit on top.
A lower layer importing a higher one would tie the case format to the service."""

from __future__ import annotations

import ast

from .conftest import ROOT

BELOW = {"schemas": set(), "solver": {"schemas"}, "service": {"schemas", "solver"}}
LAYERS = {"schemas", "solver", "service", "validate", "tests"}


def imported_packages(path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out & LAYERS


def test_no_import_runs_up_the_house() -> None:
    bad = []
    for layer, allowed in BELOW.items():
        for f in sorted((ROOT / layer).rglob("*.py")):
            up = imported_packages(f) - allowed - {layer}
            if up:
                bad.append(f"{f.relative_to(ROOT)} imports {sorted(up)}")
    assert not bad, "\n".join(bad)


# Inside solver/: each package imports only those below it (errors is everyone's).
SOLVER_FLOORS = [
    "errors",
    "setup",
    "device",
    "motion",
    "fluid",
    "body",
    "coupling",
    "run",
    "tools",
    "cli",
]


def solver_packages(path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            parts = node.module.split(".")
            if parts[0] == "solver" and len(parts) > 1:
                out.add(parts[1])
            elif parts[0] == "solver":
                out |= {a.name for a in node.names}
    return out


def test_solver_packages_import_only_those_below_them() -> None:
    bad = []
    for f in sorted((ROOT / "solver").rglob("*.py")):
        rel = f.relative_to(ROOT / "solver").parts
        here = (
            rel[0].removesuffix(".py")
            if len(rel) > 1 or rel[0] in ("cli.py", "errors.py")
            else None
        )
        if here not in SOLVER_FLOORS:
            continue
        below = set(SOLVER_FLOORS[: SOLVER_FLOORS.index(here) + 1]) | {"__version__"}
        up = solver_packages(f) - below
        if up:
            bad.append(f"{f.relative_to(ROOT)} imports solver.{sorted(up)}")
    assert not bad, "\n".join(bad)
