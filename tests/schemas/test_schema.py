"""The case format: the exported JSON Schema matches the models; impossible values are refused
with a message that names the field and the rule."""

from __future__ import annotations

import copy
import json

import pytest
from pydantic import ValidationError

from schemas.case import Case
from schemas.export import SCHEMA_PATH, case_schema_text
from service.openapi import OPENAPI_PATH, openapi_text

from ..conftest import CASES, load_case_dict


def test_exported_schema_matches_models() -> None:
    assert SCHEMA_PATH.read_text() == case_schema_text(), "run `make schema` and commit"


def test_exported_openapi_matches_the_app() -> None:
    assert OPENAPI_PATH.read_text() == openapi_text(), "run `make schema` and commit"


@pytest.mark.parametrize("name", sorted(p.name for p in CASES.glob("*.json")))
def test_example_cases_validate(name: str) -> None:
    Case.model_validate(load_case_dict(name))


def _mutate(path: list, value: object) -> dict:
    d = copy.deepcopy(load_case_dict("still_water2d.json"))
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return d


BAD = [
    (["name"], "x" * 129, "name", "at most 128 characters"),
    (["dp"], 0.0, "dp", "greater than or equal to 0.000001"),
    (["dp"], -0.01, "dp", "greater than or equal to 0.000001"),
    (["dp"], 5e-324, "dp", "greater than or equal to 0.000001"),
    (["dp"], 1e308, "dp", "less than or equal to 100"),
    (["time", "end"], float("inf"), "time.end", "finite number"),
    (["time", "end"], 1e12, "time.end", "less than or equal to 1000000"),
    (["constants", "gravity"], [0.0, 0.0, float("nan")], "constants.gravity.2", "finite number"),
    (
        ["constants", "gravity"],
        [0.0, 0.0, -1e308],
        "constants.gravity.2",
        "greater than or equal to -1000000",
    ),
    (["constants", "gamma"], 1.0, "constants.gamma", "gamma must be > 1"),
    (["numerics", "cfl"], 0.0, "numerics.cfl", "(0, 1]"),
    (["numerics", "cfl"], 1.5, "numerics.cfl", "(0, 1]"),
    (["numerics", "kernel"], "gaussian", "numerics.kernel", "wendland"),
    (["unknown_field"], 1, "unknown_field", "Extra inputs are not permitted"),
    (["time", "end"], 0, "time.end", "greater than 0"),
]


@pytest.mark.parametrize(("path", "value", "field", "rule"), BAD)
def test_bad_values_are_refused(path: list, value: object, field: str, rule: str) -> None:
    with pytest.raises(ValidationError) as exc:
        Case.model_validate(_mutate(path, value))
    locs = [".".join(str(x) for x in e["loc"]) for e in exc.value.errors()]
    assert field in locs
    assert rule in str(exc.value)


def test_one_mk_two_roles_is_refused() -> None:
    d = load_case_dict("still_water2d.json")
    d["geometry"][1]["mk"] = 10  # the fluid's mk, drawn as boundary
    with pytest.raises(ValidationError, match=r"geometry\[1\]\.mk: mk 10 is drawn as both"):
        Case.model_validate(d)


def test_nothing_to_move_is_refused() -> None:
    d = load_case_dict("still_water2d.json")
    d["geometry"] = [g for g in d["geometry"] if g["role"] != "fluid"]
    d["probes"] = []
    with pytest.raises(ValidationError, match="nothing to move"):
        Case.model_validate(d)


def test_probe_outside_explicit_domain_is_refused() -> None:
    d = load_case_dict("still_water2d.json")
    d["domain"] = {"min": [-0.1, 0, -0.1], "max": [0.5, 0, 0.5]}
    d["probes"][0]["position"] = [2.0, 0.0, 0.1]
    with pytest.raises(ValidationError, match=r"probes\[0\].*outside the domain"):
        Case.model_validate(d)


def test_every_field_has_a_description() -> None:
    schema = json.loads(SCHEMA_PATH.read_text())
    missing = []
    for name, model in [("Case", schema), *schema["$defs"].items()]:
        for field, spec in model.get("properties", {}).items():
            if "description" not in spec and field not in ("shape", "kind"):
                missing.append(f"{name}.{field}")
    assert not missing, missing


@pytest.mark.parametrize("mk,rule", [(10, "not a boundary mk"), (7, "not a boundary mk")])
def test_body_force_on_fluid_or_undrawn_mk_is_refused(mk: int, rule: str) -> None:
    d = load_case_dict("still_water2d.json")
    d["probes"] = [{"kind": "body_force", "name": "f", "mk": mk, "interval": 0.01}]
    with pytest.raises(ValidationError, match=rf"probes\[0\]\.mk: {mk} is {rule}"):
        Case.model_validate(d)


@pytest.mark.parametrize(
    "dim,fluid,axis,period,rule",
    [
        (2, False, "y", 0.1, "needs dimension 3"),
        (3, True, "x", 0.5, "periodic fluid along x with flexible bodies is not supported"),
        (3, False, "y", 0.01, "below 4h"),
    ],
)
def test_periodicity_rules(dim: int, fluid: bool, axis: str, period: float, rule: str) -> None:
    """A y-periodic body in its fluid is allowed (3D: tests/coupling/test_fsi3d.py); along x
    a body's pairs carry no period, so that is refused."""
    geo = [
        {
            "shape": "box",
            "mk": 1,
            "role": "boundary",
            "point": [0, 0, 0],
            "size": [0.1, 0.0 if dim == 2 else 0.03, 0.03],
        }
    ]
    if fluid:
        geo.append(
            {
                "shape": "box",
                "mk": 10,
                "role": "fluid",
                "point": [0.2, 0, 0],
                "size": [0.05, 0.03, 0.05],
            }
        )
    d = {
        "dimension": dim,
        "dp": 0.005,
        "geometry": geo,
        "periodicity": {axis: period},
        "flexible_bodies": [
            {
                "mk": 1,
                "density": 1000,
                "youngs_modulus": 1e6,
                "poisson_ratio": 0.3,
                "constitutive_model": "svk" if dim == 3 else "plane_strain",
            }
        ],
        "time": {"end": 1.0, "output_interval": 1.0},
    }
    with pytest.raises(ValidationError, match=rf"periodicity\.{axis}: .*{rule}"):
        Case.model_validate(d)
