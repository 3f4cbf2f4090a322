"""Reading GenCase XML: element helpers that name the line of what they refuse, and
series files."""

from __future__ import annotations

import re
from pathlib import Path

from lxml import etree

from solver.errors import CaseError


class ImportFailure(CaseError):
    """The XML cannot be imported; the message names the line and the element."""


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
