"""Errors with a meaning for the command line: a refused case (exit 2), a stopped run (exit 1)."""


class CaseError(ValueError):
    """The case cannot be run as written; the message names the field and the rule."""


class RunStopped(RuntimeError):
    """The run could not continue; the message says why. Results written so far stay valid."""


def field_rule(loc: tuple[object, ...], msg: str) -> tuple[str, str]:
    """A pydantic error as (field path, rule): `flexible_bodies[0].mk`-style paths; a
    cross-field rule, whose location is the model itself, names its field first in the
    message ('probes: names must be unique'), and that name is taken as the field."""
    path = ""
    for part in (str(x) for x in loc if x != "body"):
        path += f"[{part}]" if part.isdigit() else (f".{part}" if path else part)
    return message_field(msg.removeprefix("Value error, "), path)


def message_field(msg: str, default: str = "") -> tuple[str, str]:
    """'flexible_bodies[0].mk: rule' -> ('flexible_bodies[0].mk', 'rule'), when the
    location does not already name a field."""
    head, sep, rest = msg.partition(": ")
    if not default and sep and head and " " not in head:
        return head, rest
    return default, msg


def validation_lines(exc: object, title: str) -> str:
    """A pydantic ValidationError as one line per offending field."""
    rows = [field_rule(tuple(e["loc"]), str(e["msg"])) for e in exc.errors()]  # type: ignore[attr-defined]
    return title + "\n" + "\n".join(f"  {f or '(case)'}: {r}" for f, r in rows)
