"""The example cases as validations vary them: one builder for every study."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

CASES = Path(__file__).resolve().parent.parent / "cases"


def case_variant(name: str, **overrides: Any) -> dict[str, Any]:
    """cases/<name> as a dict, with fields replaced: a keyword sets a top-level field, and
    a double underscore reaches into a block (numerics__cfl=0.3, time__end=1.0)."""
    d = json.loads((CASES / name).read_text())
    for key, value in overrides.items():
        *path, last = key.split("__")
        node = d
        for p in path:
            node = node.setdefault(p, {})
        node[last] = copy.deepcopy(value)
    return d
