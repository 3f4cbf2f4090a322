"""execution/special/inout and the Shifting parameters: open boundaries and shifting.

A DualSPHysics zone is given by the fluid particles of one mk (zone2d/particles mkfluid,
direction) and extends `layers` dp back from them; flexsph's zone is a face and a direction.
The face is the plane of the box face that mk was drawn as (a drawbox with one boxfill face),
across the box's other extent; DualSPHysics' first layer sits on that plane too, so the two
zones cover the same nodes to within half a dp (flexsph keeps the particles on the face as
fluid). What cannot be carried exactly is listed.
"""

from __future__ import annotations

from typing import Any

from lxml import etree

from solver.tools.dsph.xml import ImportFailure, _attr, _child, _elements, _num, _where

_DIRECTIONS = {
    "right": "+x",
    "left": "-x",
    "front": "+y",
    "back": "-y",
    "top": "+z",
    "bottom": "-z",
}
_FACE_OF = {"+x": "left", "-x": "right", "+y": "front", "-y": "back", "+z": "bottom", "-z": "top"}
_SHIFT_MODES = {0: "off", 1: "no_boundaries", 2: "no_fixed", 3: "full", 4: "full"}


class Inout:
    """The _Importer's inlet/outlet zones and shifting (a mixin)."""

    def inout(self) -> None:
        el = self.root.find("execution/special/inout")
        if el is None:
            return
        zones = []
        for k, z in enumerate(el.findall("inoutzone")):
            zones.append(self._zone(z, k))
        for c in _elements(el):
            if c.tag != "inoutzone":
                self.note(c, f"<{c.tag}> of inout is not carried")
        self.case["inout"] = zones

    def _zone(self, z: etree._Element, k: int) -> dict[str, Any]:
        zd = _child(z, "zone2d", required=False)
        if zd is None:
            raise ImportFailure(f"{_where(z)}: only zone2d/particles zones are carried")
        parts = _child(zd, "particles")
        mk = int(_num(parts, "mkfluid")) + self.boundcount
        word = _attr(parts, "direction").strip().lower()
        if word not in _DIRECTIONS:
            raise ImportFailure(
                f"{_where(parts)}: direction '{word}' is not one of {sorted(_DIRECTIONS)}"
            )
        direction = _DIRECTIONS[word]
        face = self._zone_face(parts, mk, direction)
        layers = int(_num(_child(z, "layers"), "value"))
        out: dict[str, Any] = {
            "name": f"zone{k}_mk{mk - self.boundcount}",
            "mk": mk,
            "face": face,
            "direction": direction,
            "layers": layers,
        }
        out["refilling"] = self._refilling(z)
        treat = _child(z, "inputtreatment", required=False)
        t = int(_num(treat, "value")) if treat is not None else 0
        if t == 0:
            self.note(
                treat if treat is not None else z,
                "inputtreatment 0 (no change) is carried as 'convert'",
            )
        out["input_treatment"] = "remove" if t == 2 else "convert"
        out["velocity"] = self._zone_velocity(z, face, direction)
        out["density"] = self._zone_density(z)
        for c in _elements(z):
            if c.tag not in (
                "refilling",
                "inputtreatment",
                "layers",
                "zone2d",
                "imposevelocity",
                "imposerhop",
                "imposezsurf",
            ):
                self.note(c, f"<{c.tag}> of an inout zone is not carried")
        return out

    def _zone_face(self, el: etree._Element, mk: int, direction: str) -> dict[str, list[float]]:
        want = _FACE_OF[direction]
        for g in self.geometry:
            fill = g.get("fill", {})
            if g["mk"] == mk and g["shape"] == "box" and fill.get("faces") == [want]:
                lo = list(g["point"])
                hi = [a + b for a, b in zip(g["point"], g["size"], strict=True)]
                axis = "xyz".index(direction[1])
                plane = lo[axis] if want in ("left", "front", "bottom") else hi[axis]
                lo[axis] = hi[axis] = plane
                if self.dim == 2:
                    lo[1] = hi[1] = 0.0
                return {"min": lo, "max": hi}
        raise ImportFailure(
            f"{_where(el)}: mkfluid {mk - self.boundcount} is not drawn as a box's {want} face "
            "(boxfill); flexsph needs the zone's face"
        )

    def _refilling(self, z: etree._Element) -> str:
        r = _child(z, "refilling", required=False)
        v = int(_num(r, "value")) if r is not None else 1
        if v == 1:
            self.note(r if r is not None else z, "refilling 1 (below zsurf) is carried as 'simple'")
        if v == 2:
            self.note(r, "refilling 2 (advanced, reverse flows) is carried as 'simple'")
        return "simple"

    def _zone_velocity(self, z: etree._Element, face: dict, direction: str) -> dict[str, Any]:
        iv = _child(z, "imposevelocity", required=False)
        mode = int(_num(iv, "mode")) if iv is not None else 0
        if mode == 2:
            return {"mode": "extrapolated"}
        if mode == 0:
            v = _child(iv, "velocity", required=False) if iv is not None else None
            return {"mode": "fixed", "speed": _num(v, "v") if v is not None else 0.0}
        if mode != 1:
            raise ImportFailure(f"{_where(iv)}: imposevelocity mode {mode} is not 0, 1 or 2")
        v3 = _child(iv, "velocitytimes3", required=False)
        if v3 is None:
            vt = _child(iv, "velocitytimes", required=True)
            rows = vt.findall("timevalue")
            return {
                "mode": "series",
                "times": [_num(r, "time") for r in rows],
                "values": [_num(r, "v") for r in rows],
            }
        # three points (z, v), (z2, v2), (z3, v3) a parabola passes through: flexsph's
        # parabolic profile is zero at the face's edges, so it carries v = v3 = 0 at them
        axis = 2 if direction[1] == "x" else 0
        lo, hi = face["min"][axis], face["max"][axis]
        times, means = [], []
        for r in v3.findall("timevalue"):
            za, zb, zc = (_num(r, a) for a in ("z", "z2", "z3"))
            va, vb, vc = (_num(r, a) for a in ("v", "v2", "v3"))
            if (
                va != 0
                or vc != 0
                or abs(za - lo) > 1e-9
                or abs(zc - hi) > 1e-9
                or abs(zb - 0.5 * (lo + hi)) > 1e-9
            ):
                self.note(
                    r,
                    "velocitytimes3 row is not zero at the face's edges with its peak "
                    "mid-face; carried as that parabola with the same peak",
                )
            times.append(_num(r, "time"))
            means.append(vb / 1.5)  # 2D: a parabola's mean is 2/3 of its peak
        return {"mode": "series", "profile": "parabolic", "times": times, "values": means}

    def _zone_density(self, z: etree._Element) -> dict[str, Any]:
        ir = _child(z, "imposerhop", required=False)
        mode = int(_num(ir, "mode")) if ir is not None else 0
        if mode == 2:
            return {"mode": "extrapolated"}
        if mode == 1:
            zs = z.find("imposezsurf/zsurf")
            if zs is None:
                raise ImportFailure(
                    f"{_where(ir)}: imposerhop 1 (hydrostatic) needs imposezsurf/zsurf"
                )
            return {"mode": "hydrostatic", "free_surface_z": _num(zs, "value")}
        if mode != 0:
            raise ImportFailure(f"{_where(ir)}: imposerhop mode {mode} is not 0, 1 or 2")
        rv = _child(ir, "rhop", required=False) if ir is not None else None
        return {"mode": "fixed", **({"value": _num(rv, "v")} if rv is not None else {})}

    def shifting(self, p: etree._Element, key: str, value: float, sh: dict[str, Any]) -> None:
        """Shifting (mode), ShiftCoef (DualSPHysics' negative A), ShiftTFS (0: none)."""
        if key == "Shifting":
            v = int(value)
            if v not in _SHIFT_MODES:
                raise ImportFailure(f"{_where(p)}: Shifting {v} is not 0..4")
            if v == 4:
                self.note(p, "Shifting 4 (full advanced) is carried as full (3)")
            sh["mode"] = _SHIFT_MODES[v]
        elif key == "ShiftCoef":
            sh["coefficient"] = -value
        elif key == "ShiftTFS":
            sh["free_surface_threshold"] = value if value > 0 else None
