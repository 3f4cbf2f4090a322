"""validate's shared builders: case_variant reaches into blocks; RunCache gives back what it
was given and nothing when asked to run afresh."""

from __future__ import annotations

from validate.cache import RunCache
from validate.cases import case_variant

from ..conftest import load_case_dict


def test_case_variant_overrides_top_level_and_nested_fields() -> None:
    d = case_variant("dambreak2d.json", dp=0.01, numerics__cfl=0.3, time__end=0.5)
    base = load_case_dict("dambreak2d.json")
    assert d["dp"] == 0.01 and d["numerics"]["cfl"] == 0.3 and d["time"]["end"] == 0.5
    assert d["numerics"]["kernel"] == base["numerics"]["kernel"]  # the rest untouched
    assert d["time"]["output_interval"] == base["time"]["output_interval"]


def test_run_cache_round_trip_and_fresh(tmp_path) -> None:
    c = RunCache(tmp_path, prefix="row_", sanitise=True)
    assert c.get("a b/c") is None
    c.put("a b/c", {"x": 1.5})
    assert c.path("a b/c").name == "row_a_b_c.json" and c.get("a b/c") == {"x": 1.5}
    assert RunCache(tmp_path, fresh=True, prefix="row_", sanitise=True).get("a b/c") is None
