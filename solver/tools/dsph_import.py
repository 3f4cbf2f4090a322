"""Import a DualSPHysics GenCase definition (CASE_Def.xml) into a flexsph case.

The subset carried over is what the flexible-structure examples use plus what such cases
commonly hold: constantsdef, geometry/definition, the drawing commands of mainlist (in order),
motion/objreal, execution/special/flexstrucs and the execution/parameters that map to flexsph
numerics. Everything else is reported, line by line, as not carried, with the reason.
Malformed XML, unknown drawing commands and missing motion files are errors that name the
line and the element.

Mk numbering is DualSPHysics' own global Mk: a boundary keeps its mkbound, a fluid gets
mkfluid + mkconfig/boundcount (240 unless the XML says otherwise), the numbers DualSPHysics'
own output files carry.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from lxml import etree
from pydantic import TypeAdapter, ValidationError

from schemas.case import Case, Primitive
from solver.errors import CaseError, validation_lines

DEFAULT_BOUNDCOUNT = 240

# GenCase drawing commands flexsph knows but cannot reproduce: reported, not refused.
_KNOWN_NOT_CARRIED = {
    "rotate": "rotations of the drawing matrix are not carried; later shapes are drawn unrotated",
    "rotateline": "rotations of the drawing matrix are not carried",
    "scale": "scaling of the drawing matrix is not carried",
    "matrixsave": "matrix stack not carried (only move/matrixreset are)",
    "matrixload": "matrix stack not carried (only move/matrixreset are)",
    "setmkvoid": "void drawing (removal of particles) is not carried",
    "shapeout": "shape output for visualisation only",
    "setfrdrawmode": "floating-body drawing mode is not carried",
    "setnormal": "normals are not used by flexsph",
    "drawline": "line drawing is not carried",
    "drawtriangle": "triangle drawing is not carried",
    "drawpyramid": "pyramid drawing is not carried",
    "drawprism": "prism drawing is not carried",
    "drawbeach": "beach drawing is not carried",
    "drawpolygon": "polygon drawing is not carried",
    "drawextrude": "extrusion is not carried",
    "drawellipsoid": "ellipsoid drawing is not carried",
    "drawcone": "cone drawing is not carried",
    "drawfilestl": "STL geometry is not carried; export its particles and use a 'particles' entry",
    "drawfileply": "PLY geometry is not carried",
    "drawfilevtk": "VTK geometry is not carried",
    "drawfilecsv": "CSV geometry is not carried",
    "redraw": "redraw is not carried",
    "fillpoint": "fillpoint is not carried (fillbox is)",
    "fillfigure": "fillfigure is not carried (fillbox is)",
    "fillsphere": "fillsphere is not carried (fillbox is)",
}

# Parameters whose one value is what flexsph does: (that value, why another is not carried).
_SAME_AS_FLEXSPH: dict[str, tuple[float, str]] = {
    "Shifting": (0, "particle shifting is not carried (flexsph has none)"),
    "ViscoBoundFactor": (1, "flexsph applies the same viscosity to boundary pairs"),
    "SavePosDouble": (0, "flexsph writes positions in the run's precision"),
}

# Parameters that pick one of a few numbered options: key -> (numerics field, options).
_CHOICES: dict[str, tuple[str, dict[int, str]]] = {
    "StepAlgorithm": ("integrator", {1: "verlet", 2: "symplectic"}),
    "Kernel": ("kernel", {1: "cubic", 2: "wendland"}),
}

_FACES = {"left", "right", "bottom", "top", "front", "back"}


class ImportFailure(CaseError):
    """The XML cannot be imported; the message names the line and the element."""


@dataclass
class ImportResult:
    case: dict[str, Any]
    notes: list[str] = field(default_factory=list)  # what was not carried, and why

    def write(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.case, indent=2) + "\n")


# ----------------------------------------------------------------------------- XML helpers
def _where(el: etree._Element) -> str:
    return f"line {el.sourceline} <{el.tag}>"


def _attr(el: etree._Element, name: str, default: str | None = None) -> str:
    v = el.get(name)
    if v is None:
        if default is not None:
            return default
        raise ImportFailure(f"{_where(el)}: attribute '{name}' is missing")
    return v


def _num(el: etree._Element, name: str, default: float | None = None) -> float:
    if default is not None and el.get(name) is None:
        return default
    raw = _attr(el, name)
    try:
        return float(raw)
    except ValueError:
        raise ImportFailure(f"{_where(el)}: attribute {name}='{raw}' is not a number") from None


def _child(el: etree._Element, tag: str, required: bool = True) -> etree._Element | None:
    c = el.find(tag)
    if c is None and required:
        raise ImportFailure(f"{_where(el)}: child <{tag}> is missing")
    return c


def _xyz(
    el: etree._Element, tag: str, default: tuple[float, float, float] | None = None
) -> tuple[float, float, float]:
    c = _child(el, tag, required=default is None)
    if c is None:
        assert default is not None
        return default
    return (_num(c, "x", 0.0), _num(c, "y", 0.0), _num(c, "z", 0.0))


def _value(el: etree._Element | None, default: float | None = None) -> float | None:
    """<tag value="..."/>, as DualSPHysics writes scalars."""
    if el is None:
        return default
    return _num(el, "value", default)


def _active(el: etree._Element) -> bool:
    return el.get("active", "true").lower() not in ("false", "0")


def _elements(parent: etree._Element) -> list[etree._Element]:
    return [c for c in parent if isinstance(c.tag, str) and _active(c)]


def parse_xml(path: Path) -> etree._Element:
    if not path.is_file():
        raise ImportFailure(f"'{path}' not found")
    # No entities, no network, no DTD: a case file is data.
    parser = etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        remove_comments=True,
        huge_tree=False,
    )
    try:
        return etree.parse(str(path), parser).getroot()
    except etree.XMLSyntaxError as exc:
        line = exc.lineno if exc.lineno is not None else "?"
        raise ImportFailure(f"{path.name}: malformed XML at line {line}: {exc.msg}") from None


# ----------------------------------------------------------------------------- series files
def read_series(
    path: Path, columns: list[int], el: etree._Element
) -> tuple[list[float], list[list[float]]]:
    """Time-series file as DualSPHysics reads it: ';', ',' or blank separated, '#' comments,
    header lines (non-numeric) skipped; columns picked by index."""
    if not path.is_file():
        raise ImportFailure(f"{_where(el)}: motion file '{path.name}' not found (looked at {path})")
    rows: list[list[float]] = []
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        parts = [p for p in re.split(r"[;,\s]+", s) if p]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if rows:
                raise ImportFailure(
                    f"{_where(el)}: '{path.name}' line {n} is not numeric: {line!r}"
                ) from None
            continue  # a header line before the data
        if max(columns) >= len(vals):
            raise ImportFailure(
                f"{_where(el)}: '{path.name}' line {n} has {len(vals)} "
                f"columns, column {max(columns)} is asked for"
            )
        rows.append([vals[c] for c in columns])
    if len(rows) < 2:
        raise ImportFailure(f"{_where(el)}: '{path.name}' holds fewer than two samples")
    times = [r[0] for r in rows]
    values = [r[1:] for r in rows]
    return times, values


# ----------------------------------------------------------------------------- importer
class _Importer:
    def __init__(self, xml: Path) -> None:
        self.xml = xml
        self.root = parse_xml(xml)
        self.notes: list[str] = []
        self.case: dict[str, Any] = {}
        self.boundcount = DEFAULT_BOUNDCOUNT
        self.dim = 3
        self.plane_y = 0.0

    def note(self, el: etree._Element, text: str) -> None:
        self.notes.append(f"{_where(el)}: not carried: {text}")

    def find(self, path: str, required: bool = True) -> etree._Element | None:
        el = self.root.find(path)
        if el is None and required:
            raise ImportFailure(f"{self.xml.name}: element <{path}> is missing")
        return el

    # --------------------------------------------------------------------- sections
    def run(self) -> ImportResult:
        if self.root.tag != "case":
            raise ImportFailure(f"{_where(self.root)}: the root element must be <case>")
        stem = self.xml.stem
        self.case["name"] = stem[:-4] if stem.endswith("_Def") else stem
        self.case["description"] = f"Imported from DualSPHysics' {self.xml.name}."
        mkc = self.find("casedef/mkconfig", required=False)
        if mkc is not None:
            self.boundcount = int(_num(mkc, "boundcount", DEFAULT_BOUNDCOUNT))
        self.definition()
        self.constants()
        self.commands()
        self.motion()
        self.flexstrucs()
        self.parameters()
        casedef = self.find("casedef")
        assert casedef is not None
        for el in _elements(casedef):
            if el.tag not in ("constantsdef", "mkconfig", "geometry", "motion"):
                self.note(el, "section not used by flexsph")
        ex = self.root.find("execution")
        if ex is not None:
            for el in _elements(ex):
                if el.tag not in ("special", "parameters"):
                    self.note(el, "section not used by flexsph")
        return ImportResult(case=self.case, notes=self.notes)

    def definition(self) -> None:
        d = self.find("casedef/geometry/definition")
        assert d is not None
        self.case["dp"] = _num(d, "dp")
        pmin = _xyz(d, "pointmin")
        pmax = _xyz(d, "pointmax")
        # GenCase: a case is 2D when pointmin.y == pointmax.y; particles lie on that plane.
        self.dim = 2 if pmin[1] == pmax[1] else 3
        self.plane_y = pmin[1]
        self.pmin, self.pmax = pmin, pmax
        self.case["dimension"] = self.dim
        self.case["lattice_origin"] = list(pmin)
        if self.dim == 2 and pmin[1] != 0.0:
            self.notes.append(f"{_where(d)}: the 2D plane y = {pmin[1]} becomes y = 0")

    def constants(self) -> None:
        c = self.find("casedef/constantsdef")
        assert c is not None
        const: dict[str, Any] = {}
        numerics = self.case.setdefault("numerics", {})
        hswl: tuple[etree._Element, Any] | None = None
        speedsystem: tuple[etree._Element, Any] | None = None
        for el in _elements(c):
            tag = el.tag
            if tag == "gravity":
                const["gravity"] = [_num(el, "x", 0.0), _num(el, "y", 0.0), _num(el, "z", 0.0)]
            elif tag == "rhop0":
                const["rho0"] = _value(el)
            elif tag == "gamma":
                const["gamma"] = _value(el)
            elif tag == "coefsound":
                const["coefsound"] = _value(el)
            elif tag == "hswl":
                if el.get("auto", "false").lower() != "true":
                    hswl = (el, _value(el))
            elif tag == "speedsound":
                if el.get("auto", "false").lower() != "true":
                    const["c0"] = _value(el)
            elif tag == "coefh":
                self.case["coefh"] = _value(el)
            elif tag == "hdp":
                # h = hdp * dp; flexsph's coefh is h / (sqrt(dim) dp).
                self.case["coefh"] = float(_value(el)) / math.sqrt(self.dim)  # type: ignore[arg-type]
            elif tag == "cflnumber":
                numerics["cfl"] = _value(el)
            elif tag == "lattice":
                if _num(el, "bound", 1) != 1 or _num(el, "fluid", 1) != 1:
                    self.note(
                        el,
                        "staggered lattices (2) are not carried; flexsph draws the "
                        "cubic lattice (1)",
                    )
            elif tag == "speedsystem":
                if el.get("auto", "true").lower() != "true":
                    speedsystem = (el, _value(el))
            else:
                self.note(el, "constant not used by flexsph")
        # GenCase: speedsound = coefsound * speedsystem unless given; speedsystem =
        # sqrt(|g| hswl) (the dam-break front speed) unless given; hswl = the fluid's
        # height unless given. So a given speedsystem makes hswl irrelevant.
        if speedsystem is not None and "c0" not in const:
            const["c0"] = float(const.get("coefsound", 10.0)) * float(speedsystem[1])
            self.notes.append(
                f"{_where(speedsystem[0])}: c0 = coefsound x speedsystem = {const['c0']:g} m/s"
            )
        elif speedsystem is not None:
            self.note(speedsystem[0], "speedsystem not used: speedsound is given")
        if hswl is not None and "c0" in const:
            self.note(hswl[0], "hswl not used: c0 is set")
        elif hswl is not None:
            const["hswl"] = hswl[1]
        self.case["constants"] = const

    # --------------------------------------------------------------------- drawing
    def _partial_case(self) -> Case:
        """The geometry drawn so far, so that fillbox can see it. Only what drawing reads
        (dimension, dp, lattice origin, the entries) is set: the rest of the case is not
        known yet, so the model's cross-field rules are not run."""
        geometry = [TypeAdapter(Primitive).validate_python(g) for g in self.geometry]
        return Case.model_construct(
            dimension=self.dim,
            dp=float(self.case["dp"]),
            lattice_origin=tuple(self.case["lattice_origin"]),
            geometry=geometry,
        )

    def commands(self) -> None:
        ml = self.find("casedef/geometry/commands/mainlist")
        assert ml is not None
        self.geometry: list[dict[str, Any]] = []
        mk: tuple[str, int] | None = None
        mode = "full"
        offset = np.zeros(3)
        for el in _elements(ml):
            tag = el.tag
            if tag == "setdrawmode":
                mode = _attr(el, "mode").strip().lower()
                if mode not in ("full", "solid", "face"):
                    raise ImportFailure(
                        f"{_where(el)}: mode '{mode}' is not one of full, solid, face"
                    )
                if mode == "solid":
                    self.notes.append(
                        f"{_where(el)}: mode 'solid' drawn as 'full' (flexsph "
                        "fills shapes including their surface nodes)"
                    )
            elif tag == "setmkfluid":
                mk = ("fluid", int(_num(el, "mk")) + self.boundcount)
            elif tag == "setmkbound":
                mk = ("boundary", int(_num(el, "mk")))
            elif tag == "setshapemode":
                txt = (el.text or "").strip().lower()
                if txt not in ("", "dp", "actual | dp", "dp | actual"):
                    self.note(
                        el,
                        f"shape mode '{txt}': flexsph places shapes on the lattice "
                        "as GenCase's default mode does",
                    )
            elif tag == "move":
                offset = offset + np.array(
                    [_num(el, "x", 0.0), _num(el, "y", 0.0), _num(el, "z", 0.0)]
                )
            elif tag == "matrixreset":
                offset = np.zeros(3)
            elif tag in ("drawbox", "drawsphere", "drawcylinder", "drawpoint", "fillbox"):
                if mk is None:
                    raise ImportFailure(f"{_where(el)}: drawn before any setmkfluid or setmkbound")
                self.draw(el, mk, mode, offset)
            elif tag in _KNOWN_NOT_CARRIED:
                self.note(el, _KNOWN_NOT_CARRIED[tag])
            else:
                raise ImportFailure(f"{_where(el)}: unknown drawing command '{tag}'")
        if not self.geometry:
            raise ImportFailure(f"{_where(ml)}: draws nothing")
        self.case["geometry"] = self.geometry

    def _fill(self, mode: str) -> dict[str, Any]:
        return {"mode": "shell", "layers": 1} if mode == "face" else {"mode": "solid"}

    def _check_plane(self, el: etree._Element, ylo: float, yhi: float) -> None:
        if self.dim == 2 and not (ylo - 1e-9 <= self.plane_y <= yhi + 1e-9):
            raise ImportFailure(
                f"{_where(el)}: the shape spans y {ylo}..{yhi} and misses the "
                f"2D plane y = {self.plane_y}; GenCase would draw nothing"
            )

    def draw(self, el: etree._Element, mk: tuple[str, int], mode: str, off: np.ndarray) -> None:
        role, label = mk
        base: dict[str, Any] = {"mk": label, "role": role}
        tag = el.tag
        if tag == "drawbox":
            p = np.array(_xyz(el, "point")) + off
            s = np.array(_xyz(el, "size"))
            self._check_plane(el, p[1], p[1] + s[1])
            fill_el = _child(el, "boxfill", required=False)
            words = (
                {w.strip().lower() for w in (fill_el.text or "solid").split("|")}
                if fill_el is not None
                else {"solid"}
            )
            if "solid" in words:
                fill = self._fill(mode)
            else:
                faces = (
                    {"left", "right", "bottom", "top", "front", "back"} if "all" in words else words
                )
                bad = faces - _FACES
                if bad:
                    raise ImportFailure(
                        f"{_where(fill_el)}: unknown box face(s) {sorted(bad)}; "
                        "use solid or left|right|bottom|top|front|back|all"
                    )
                fill = {"mode": "shell", "layers": 1, "faces": sorted(faces)}
            for c in el:
                if isinstance(c.tag, str) and c.tag not in ("boxfill", "point", "size"):
                    self.note(c, f"<{c.tag}> of drawbox is not carried")
            self.geometry.append(
                {**base, "shape": "box", "point": p.tolist(), "size": s.tolist(), "fill": fill}
            )
        elif tag == "drawsphere":
            c = np.array(_xyz(el, "point")) + off
            r = _num(el, "radius")
            self._check_plane(el, c[1] - r, c[1] + r)
            self.geometry.append(
                {
                    **base,
                    "shape": "sphere",
                    "center": c.tolist(),
                    "radius": r,
                    "fill": self._fill(mode),
                }
            )
        elif tag == "drawcylinder":
            pts = el.findall("point")
            if len(pts) != 2:
                raise ImportFailure(f"{_where(el)}: a cylinder needs two <point> children")
            p1 = np.array([_num(pts[0], a, 0.0) for a in "xyz"]) + off
            p2 = np.array([_num(pts[1], a, 0.0) for a in "xyz"]) + off
            r = _num(el, "radius")
            if self.dim == 2:
                raise ImportFailure(
                    f"{_where(el)}: drawcylinder in a 2D case; draw a circle with drawsphere"
                )
            self.geometry.append(
                {
                    **base,
                    "shape": "cylinder",
                    "point1": p1.tolist(),
                    "point2": p2.tolist(),
                    "radius": r,
                    "fill": self._fill(mode),
                }
            )
        elif tag == "drawpoint":
            p = np.array([_num(el, a, 0.0) for a in "xyz"]) + off
            self.geometry.append({**base, "shape": "particles", "points": [p.tolist()]})
        else:
            self.fillbox(el, base, off)

    def fillbox(self, el: etree._Element, base: dict[str, Any], off: np.ndarray) -> None:
        """GenCase's fillbox: the void nodes inside the box connected (face-adjacent) to the
        seed, bounded by what is drawn so far, become particles of the current mk."""
        from scipy import ndimage

        from solver.setup.geometry import generate

        mf = _child(el, "modefill", required=False)
        if mf is not None and (mf.text or "void").strip().lower() != "void":
            self.note(mf, f"modefill '{(mf.text or '').strip()}' drawn as 'void'")
        seed = np.array([_num(el, a, 0.0) for a in "xyz"]) + off
        p = np.array(_xyz(el, "point")) + off
        s = np.array(_xyz(el, "size"))
        dp = float(self.case["dp"])
        org = np.asarray(self.case["lattice_origin"], dtype=float)
        axes = [0, 2] if self.dim == 2 else [0, 1, 2]
        i0 = np.ceil((p - org) / dp - 1e-6).astype(int)
        i1 = np.floor((p + s - org) / dp + 1e-6).astype(int)
        shape = tuple(int(i1[a] - i0[a] + 1) for a in axes)
        if min(shape) <= 0:
            raise ImportFailure(f"{_where(el)}: the fill box holds no lattice node")
        occupied = np.zeros(shape, dtype=bool)
        if self.geometry:
            drawn = generate(self._partial_case(), self.xml.parent)
            idx = np.rint((drawn.pos - org) / dp).astype(int)[:, axes] - i0[axes]
            inside = np.all((idx >= 0) & (idx < np.array(shape)), axis=1)
            occupied[tuple(idx[inside].T)] = True
        si = np.rint((seed - org) / dp).astype(int)[axes] - i0[axes]
        if np.any(si < 0) or np.any(si >= np.array(shape)):
            raise ImportFailure(
                f"{_where(el)}: the seed point {seed.tolist()} lies outside the fill box"
            )
        if occupied[tuple(si)]:
            raise ImportFailure(
                f"{_where(el)}: the seed point {seed.tolist()} sits on a drawn particle"
            )
        labels, _ = ndimage.label(~occupied)
        region = np.argwhere(labels == labels[tuple(si)])
        full = np.zeros((len(region), 3))
        for k, a in enumerate(axes):
            full[:, a] = org[a] + (region[:, k] + i0[a]) * dp
        self.notes.append(
            f"{_where(el)}: filled {len(region)} nodes from the seed, written "
            "as an inline 'particles' entry"
        )
        self.geometry.append({**base, "shape": "particles", "points": full.tolist()})

    # --------------------------------------------------------------------- motion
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
    def flexstrucs(self) -> None:
        fs = self.root.find("execution/special/flexstrucs")
        sp = self.root.find("execution/special")
        if sp is not None:
            for el in _elements(sp):
                if el.tag != "flexstrucs":
                    self.note(el, "special feature not carried")
        if fs is None:
            return
        models = {1: "plane_strain", 2: "plane_stress", 3: "svk"}
        bodies = []
        for b in _elements(fs):
            if b.tag != "flexstrucbody":
                self.note(b, "only flexstrucbody is carried")
                continue
            mkb = int(_num(b, "mkbound"))
            clamps = [int(x) for x in re.split(r"[,\s]+", _attr(b, "mkclamp", "").strip()) if x]
            cm = int(_value(_child(b, "constitmodel")))  # type: ignore[arg-type]
            if cm not in models:
                raise ImportFailure(
                    f"{_where(b)}: constitmodel {cm} is not 1 (plane strain), "
                    "2 (plane stress) or 3 (St Venant-Kirchhoff)"
                )
            body = {
                "mk": mkb,
                "clamp_mks": clamps,
                "density": _value(_child(b, "density")),
                "youngs_modulus": _value(_child(b, "youngmod")),
                "poisson_ratio": _value(_child(b, "poissratio")),
                "constitutive_model": models[cm],
                "hourglass_factor": _value(_child(b, "hgfactor", required=False), 0.0),
            }
            for c in _elements(b):
                if c.tag not in ("density", "youngmod", "poissratio", "constitmodel", "hgfactor"):
                    self.note(c, "flexstrucbody setting not carried")
            if mkb not in getattr(self, "_nulls", set()):
                self.notes.append(
                    f"{_where(b)}: mkbound {mkb} has no mvnull objreal tag; "
                    "DualSPHysics needs one, flexsph does not"
                )
            bodies.append(body)
        if bodies:
            self.case["flexible_bodies"] = bodies

    # --------------------------------------------------------------------- parameters
    def parameters(self) -> None:
        ps = self.find("execution/parameters")
        assert ps is not None
        num = self.case.setdefault("numerics", {})
        time: dict[str, Any] = {}
        visco: float | None = None
        visco_kind = "artificial"
        dens_kind: str | None = None
        dens_delta: float | None = None
        rho_out: dict[str, float] = {}
        for p in _elements(ps):
            if p.tag != "parameter":
                self.note(p, "not a <parameter>")
                continue
            key = _attr(p, "key")
            raw = _attr(p, "value")

            def fval(key: str = key, raw: str = raw, p: etree._Element = p) -> float:
                try:
                    return float(raw)
                except ValueError:
                    raise ImportFailure(f"{_where(p)}: {key}='{raw}' is not a number") from None

            if key in _CHOICES:
                target, options = _CHOICES[key]
                v = int(fval())
                if v not in options:
                    allowed = ", ".join(f"{k} ({n})" for k, n in options.items())
                    raise ImportFailure(f"{_where(p)}: {key} {v} is not one of {allowed}")
                num[target] = options[v]
            elif key == "VerletSteps":
                num["verlet_steps"] = int(fval())
            elif key == "ViscoTreatment":
                v = int(fval())
                if v == 1:
                    visco_kind = "artificial"
                elif v in (2, 3):
                    visco_kind = "laminar"
                    self.notes.append(
                        f"{_where(p)}: ViscoTreatment {v} carried as laminar "
                        "viscosity; the SPS turbulence term is not carried"
                    )
                else:
                    raise ImportFailure(f"{_where(p)}: ViscoTreatment {v} is not 1, 2 or 3")
            elif key == "Visco":
                visco = fval()
            elif key == "DensityDT":
                v = int(fval())
                kinds = {0: "none", 1: "molteni", 2: "fourtakas", 3: "fourtakas"}
                if v not in kinds:
                    raise ImportFailure(f"{_where(p)}: DensityDT {v} is not 0..3")
                if v == 3:
                    self.notes.append(
                        f"{_where(p)}: DensityDT 3 (Fourtakas full) carried as Fourtakas"
                    )
                dens_kind = kinds[v]
            elif key == "DensityDTvalue":
                dens_delta = fval()
            elif key == "TimeMax":
                time["end"] = fval()
            elif key == "TimeOut":
                time["output_interval"] = fval()
            elif key == "CFLnumber":
                num["cfl"] = fval()
            elif key == "Boundary":
                if int(fval()) != 1:
                    self.note(
                        p,
                        f"Boundary={raw}: flexsph uses the dynamic boundary "
                        "condition (DBC, Boundary=1); mDBC is not carried",
                    )
            elif key == "PartsOutMax":
                num["max_excluded_fraction"] = fval()
            elif key in _SAME_AS_FLEXSPH and fval() == _SAME_AS_FLEXSPH[key][0]:
                pass  # DualSPHysics' setting is what flexsph does
            elif key in _SAME_AS_FLEXSPH:
                self.note(p, f"{key}={raw}: {_SAME_AS_FLEXSPH[key][1]}")
            elif key in ("RhopOutMin", "RhopOutMax"):
                rho_out[key] = fval()
            else:
                self.note(p, f"parameter {key}={raw} has no flexsph counterpart")
        if visco is not None:
            num["viscosity"] = (
                {"kind": "artificial", "alpha": visco}
                if visco_kind == "artificial"
                else {"kind": "laminar", "nu": visco}
            )
        elif visco_kind == "laminar":
            num["viscosity"] = {"kind": "laminar"}
        if dens_kind is not None or dens_delta is not None:
            dd: dict[str, Any] = {"kind": dens_kind or "fourtakas"}
            if dens_delta is not None:
                dd["delta"] = dens_delta
            num["density_diffusion"] = dd
        if rho_out:
            rho0 = float(self.case["constants"].get("rho0", 1000.0))
            lo = rho_out.get("RhopOutMin", 700.0) / rho0
            hi = rho_out.get("RhopOutMax", 1300.0) / rho0
            num["density_band"] = [lo, hi]
        if "end" not in time:
            raise ImportFailure(f"{_where(ps)}: parameter TimeMax is missing")
        time.setdefault("output_interval", time["end"])
        self.case["time"] = time


def _value_v(el: etree._Element | None) -> float:
    """mvrotsinu writes <freq v="..."/>; older files write value=."""
    assert el is not None
    raw = el.get("v", el.get("value"))
    if raw is None:
        raise ImportFailure(f"{_where(el)}: attribute 'v' is missing")
    try:
        return float(raw)
    except ValueError:
        raise ImportFailure(f"{_where(el)}: v='{raw}' is not a number") from None


def import_dsph(xml: Path, check_scene: bool = True) -> ImportResult:
    """Convert; raise ImportFailure (line and element) or CaseError (field and rule).

    check_scene also draws the particles and builds the structures, so that a case flexsph
    cannot run (a body too thin, a clamp that holds nothing) is refused here, not at run time.
    """
    res = _Importer(xml).run()
    try:
        Case.model_validate(res.case)
    except ValidationError as exc:
        raise CaseError(validation_lines(exc, "the imported case is refused:")) from exc
    if check_scene:
        from solver.setup.check import report
        from solver.setup.scene import build_scene

        try:  # the same checks as `python -m solver check`
            report(build_scene(Case.model_validate(res.case), xml.parent))
        except CaseError as exc:
            raise CaseError(f"the imported case is refused: {exc}") from exc
    return res
