"""Inlet/outlet zones and shifting with bad values are refused, naming the field and the rule
(schemas/inout.py)."""

from __future__ import annotations

import copy

import pytest
from pydantic import ValidationError

from schemas.case import Case
from solver.errors import CaseError
from solver.setup.scene import build_scene

from ..fluid.channel import channel_dict

BASE = channel_dict(0.1, 1.0)


def _refused(d: dict) -> str:
    with pytest.raises(ValidationError) as exc:
        Case.model_validate(d)
    return str(exc.value)


def _with(path: list, value: object) -> dict:
    d = copy.deepcopy(BASE)
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return d


def test_the_channel_validates() -> None:
    Case.model_validate(BASE)


@pytest.mark.parametrize(
    ("path", "value", "field", "rule"),
    [
        (["inout", 0, "velocity", "speed"], -1.0, "velocity.speed", "points out of the fluid"),
        (
            ["inout", 0, "velocity"],
            {"mode": "series", "times": [0, 1], "values": [0, -2]},
            "velocity.values",
            "points out of the fluid",
        ),
        (
            ["inout", 0, "velocity"],
            {"mode": "series", "times": [1, 0], "values": [0, 1]},
            "velocity.times",
            "must increase",
        ),
        (["inout", 0, "face", "max"], [0.5, 0, 1.0], "face", "perpendicular to the direction"),
        (["inout", 0, "face", "max"], [0, 0, 0], "face", "max must exceed min"),
        (["inout", 0, "layers"], 2, "layers", "thinner than the kernel support"),
        (["inout", 0, "layers"], 0, "layers", "greater than or equal to 1"),
        (["inout", 0, "direction"], "+y", "direction", "out of the 2D x-z plane"),
        (["inout", 0, "direction"], "up", "direction", "'+x'"),
        (["inout", 0, "mk"], 0, "mk", "a zone's mk is fluid"),
        (["inout", 0, "density"], {"mode": "hydrostatic"}, "free_surface_z", "required"),
        (["inout", 0, "name"], "in let", "name", "pattern"),
        (
            ["numerics", "shifting"],
            {"mode": "full", "free_surface_threshold": 2.0},
            "free_surface_threshold",
            "every particle would count as free surface",
        ),
        (["numerics", "shifting"], {"mode": "sideways"}, "shifting.mode", "'off'"),
        (["numerics", "shifting"], {"mode": "full", "coefficient": -1}, "coefficient", ">= 0"),
    ],
)
def test_bad_zone_values_are_refused(path: list, value: object, field: str, rule: str) -> None:
    msg = _refused(_with(path, value))
    assert field in msg and rule in msg, msg


def test_overlapping_zones_are_refused() -> None:
    d = copy.deepcopy(BASE)
    d["inout"][1]["face"] = {"min": [-0.1, 0, 0], "max": [-0.1, 0, 1.0]}
    d["inout"][1]["direction"] = "+x"
    msg = _refused(d)
    assert "overlaps inout[0]" in msg


def test_zone_outside_the_domain_is_refused() -> None:
    d = copy.deepcopy(BASE)
    d["domain"] = {"min": [-0.6, 0, -1], "max": [3.2, 0, 2]}
    msg = _refused(d)
    assert "inout[1]" in msg and "outside the domain" in msg


def test_capacity_below_the_drawn_particles_is_refused() -> None:
    d = copy.deepcopy(BASE)
    d["numerics"]["particle_capacity"] = 10
    with pytest.raises(CaseError, match="numerics.particle_capacity"):
        build_scene(Case.model_validate(d))


def test_default_capacity_has_room() -> None:
    sc = build_scene(Case.model_validate(BASE))
    assert sc.n_buffer > 0
    assert sc.slots >= sc.n + sc.n_buffer + 64
