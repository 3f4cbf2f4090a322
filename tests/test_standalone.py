"""The repository stands alone: a clone without the project's shared/ folder beside it builds
and tests. conftest's audit hook refuses reads from that folder in the test processes; these
tests cover what that hook cannot see (files no test opens, child processes, make targets)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROOT

# Written in pieces so that this file does not match itself.
ESCAPES = re.compile(
    "|".join(
        [
            r"\.\./" + "shared",
            r"parent\s*/\s*[\"']" + "shared",
            r"ROOT\.parent\b",
        ]
    )
)


def tracked_files() -> list[Path]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    return [ROOT / p for p in out.splitlines()]


def test_no_code_or_make_target_names_a_path_outside_the_checkout() -> None:
    code = [
        p
        for p in tracked_files()
        if p.suffix in {".py", ".toml", ".cfg", ".sh", ".cl"}
        or p.name in {"Makefile", "Dockerfile", "run"}
    ]
    hits = []
    for p in code:
        for n, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
            if ESCAPES.search(line):
                hits.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "paths outside the checkout:\n" + "\n".join(hits)


def test_a_copy_of_the_checkout_alone_imports_and_loads_its_reference_data(tmp_path) -> None:
    """Every module imports, and every reference data set loads, from a copy of the tracked
    files in a folder with nothing beside it."""
    dest = tmp_path / "alone" / "flexsph"
    for p in tracked_files():
        if p.is_file():
            q = dest / p.relative_to(ROOT)
            q.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(p, q)
    script = """
import importlib, os, pkgutil
HERE = os.getcwd()
import validate.reference as r
for name in ("solver", "schemas", "service", "validate"):
    pkg = importlib.import_module(name)
    for m in pkgutil.walk_packages(pkg.__path__, name + "."):
        if m.name.endswith("__main__"):
            continue
        mod = importlib.import_module(m.name)
        assert mod.__file__.startswith(HERE), (m.name, mod.__file__)
assert r.featflow_csm3().shape[1] == 3
assert set(r.featflow_csm3_values()) == {"ux_A_mm", "uy_A_mm"}
t, z = r.koshizuka_oka_front()
assert len(t) == len(z) > 5
assert r.gate_lift().shape[1] == 2
print("ok")
"""
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(dest), "HOME": str(tmp_path)}
    res = subprocess.run(
        [sys.executable, "-c", script],
        cwd=dest,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0 and res.stdout.strip().endswith("ok"), res.stderr[-3000:]
