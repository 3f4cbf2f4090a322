"""motion/objreal: DualSPHysics' prescribed motions as flexsph motions."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from lxml import etree

from solver.tools.dsph.xml import (
    ImportFailure,
    _attr,
    _child,
    _elements,
    _num,
    _value_v,
    _where,
    _xyz,
    read_series,
)


class Motions:
    """The _Importer's motions (a mixin)."""

    def motion(self) -> None:
        mo = self.root.find("casedef/motion")
        if mo is None:
            return
        motions: list[dict[str, Any]] = []
        self._nulls: set[int] = set()
        for obj in _elements(mo):
            if obj.tag != "objreal":
                self.note(obj, "only objreal motions are carried")
                continue
            ref = int(_num(obj, "ref"))
            begin = _child(obj, "begin")
            assert begin is not None
            first = _attr(begin, "mov")
            start = _num(begin, "start", 0.0)
            finish = begin.get("finish")
            movs = {m.get("id"): m for m in _elements(obj) if m.tag != "begin"}
            if first not in movs:
                raise ImportFailure(
                    f"{_where(begin)}: motion id {first} is not defined in objreal ref={ref}"
                )
            m = movs[first]
            if m.get("next"):
                self.note(
                    m,
                    f"motion chains are not carried: only motion {first} of objreal "
                    f"ref={ref} is, then it holds",
                )
            for other_id, other in movs.items():
                if other_id != first:
                    self.note(
                        other,
                        f"motion {other_id} of objreal ref={ref} is not carried "
                        "(one motion per mk)",
                    )
            end = float(finish) if finish is not None else None
            dur = m.get("duration")
            if dur is not None and float(dur) > 0:
                e2 = start + float(dur)
                end = e2 if end is None else min(end, e2)
            d = self.one_motion(m, ref, start, end)
            if d is not None:
                motions.append(d)
        if motions:
            self.case["motions"] = motions

    def _axis(self, m: etree._Element) -> dict[str, Any]:
        p1 = np.array(_xyz(m, "axisp1"))
        p2 = np.array(_xyz(m, "axisp2"))
        ax = p2 - p1
        n = float(np.linalg.norm(ax))
        if n == 0:
            raise ImportFailure(f"{_where(m)}: axisp1 and axisp2 coincide")
        return {"axis_point": p1.tolist(), "axis": (ax / n).tolist()}

    def _angle_scale(self, m: etree._Element) -> float:
        units = m.get("anglesunits", "degrees").lower()
        if units not in ("degrees", "radians"):
            raise ImportFailure(f"{_where(m)}: anglesunits '{units}' is not degrees or radians")
        return math.pi / 180 if units == "degrees" else 1.0

    def one_motion(
        self, m: etree._Element, ref: int, start: float, end: float | None
    ) -> dict[str, Any] | None:
        win: dict[str, Any] = {"mk": ref, "start": start}
        if end is not None:
            win["end"] = end
        tag = m.tag
        if tag == "mvnull":
            self._nulls.add(ref)
            return None
        if tag == "mvrect":
            return {**win, "kind": "linear", "velocity": list(_xyz(m, "vel"))}
        if tag == "mvrot":
            vel = _child(m, "vel")
            assert vel is not None
            rate = _num(vel, "ang") * self._angle_scale(m)
            return {**win, "kind": "rotation", "rate": rate, **self._axis(m)}
        if tag == "mvrotsinu":
            k = self._angle_scale(m)
            freq = _value_v(_child(m, "freq"))
            ampl = _value_v(_child(m, "ampl"))
            ph_el = _child(m, "phase", required=False)
            phase = _value_v(ph_el) * k if ph_el is not None else 0.0
            return {
                **win,
                "kind": "rotation_sinusoidal",
                "amplitude": ampl * k,
                "frequency": freq,
                "phase": phase,
                **self._axis(m),
            }
        if tag == "mvfile":
            f = _child(m, "file")
            assert f is not None
            cols = [int(_num(f, "fieldtime", 0))]
            names: list[str] = []
            for a in "xyz":
                v = f.get(f"field{a}")
                if v is not None and int(v) >= 0:
                    cols.append(int(v))
                    names.append(a)
            if not names:
                raise ImportFailure(f"{_where(f)}: none of fieldx, fieldy, fieldz is given")
            times, values = read_series(self.xml.parent / _attr(f, "name"), cols, f)
            # DualSPHysics moves the object by the file's positions relative to the first one.
            v0 = values[0]
            disp = [[v - a for v, a in zip(row, v0, strict=True)] for row in values]
            return {
                **win,
                "kind": "translation_series",
                "columns": names,
                "times": times,
                "values": disp,
            }
        if tag == "mvrotfile":
            f = _child(m, "file")
            assert f is not None
            times, values = read_series(self.xml.parent / _attr(f, "name"), [0, 1], f)
            units = m.get("anglesunits", "degrees").lower()
            return {
                **win,
                "kind": "rotation_series",
                "times": times,
                "values": [v[0] for v in values],
                "angle_units": "radians" if units == "radians" else "degrees",
                **self._axis(m),
            }
        self.note(m, f"motion type <{tag}> of objreal ref={ref} is not carried")
        return None

    # --------------------------------------------------------------------- structures
