"""GenCase's expressions: `<newvarcte name="expr" .../>` defines constants, and an attribute
whose value starts with '#' is an expression of them (`x="#tank_min_x-4*Dp"`), as are
newvarcte's own values with or without the '#'. `Dp` is the definition's dp. `<list>`s are
run where `<runlist>` names them, with the constants as they are there. The importer sees the
tree after this pass: every expression replaced by its number, every runlist by the list's
commands.

Expressions are arithmetic (+ - * / ^ or **, parentheses), numbers, true/false, the
constants, pi and e, the functions sqrt, sin, cos, tan, asin, acos, atan, atan2, exp, log,
abs, min, max, pow, floor, ceil, and eval(c, a, b) (a where c is nonzero, else b); they are
parsed with Python's ast and nothing else is evaluated (no names but these, no attributes)."""

from __future__ import annotations

import ast
import copy
import math
import operator
from collections.abc import Callable

from lxml import etree

from solver.tools.dsph.xml import ImportFailure, _where

_BIN: dict[type, Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.Mod: operator.mod,
}
_CMP: dict[type, Callable[[float, float], bool]] = {
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
}
_FUNCS: dict[str, Callable[..., float]] = {
    name: getattr(math, name)
    for name in ("sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log")
}
_FUNCS.update(abs=abs, min=min, max=max, pow=math.pow, floor=math.floor, ceil=math.ceil)
_CONST = {"pi": math.pi, "e": math.e, "true": 1.0, "false": 0.0}


def evaluate(text: str, names: dict[str, float], where: str) -> float:
    """The value of one expression; ImportFailure naming `where` for anything else."""
    src = text.strip().lstrip("#").replace("^", "**")
    if src.lower() in ("true", "false"):
        return _CONST[src.lower()]
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError:
        raise ImportFailure(f"{where}: '{text}' is not an expression") from None

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id in names:
                return names[node.id]
            if node.id.lower() in _CONST:
                return _CONST[node.id.lower()]
            raise ImportFailure(f"{where}: '{node.id}' in '{text}' is not defined")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            try:
                return float(_BIN[type(node.op)](ev(node.left), ev(node.right)))
            except (ZeroDivisionError, OverflowError):
                raise ImportFailure(f"{where}: '{text}' has no finite value") from None
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _CMP:
            return float(_CMP[type(node.ops[0])](ev(node.left), ev(node.comparators[0])))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            args = [ev(a) for a in node.args]
            if node.func.id == "eval" and len(args) == 3:
                return args[1] if args[0] != 0 else args[2]
            if node.func.id in _FUNCS:
                try:
                    return float(_FUNCS[node.func.id](*args))
                except (TypeError, ValueError, OverflowError):
                    raise ImportFailure(f"{where}: '{text}' has no value") from None
        raise ImportFailure(f"{where}: '{text}' uses what a GenCase expression may not")

    value = ev(tree)
    if not math.isfinite(value):
        raise ImportFailure(f"{where}: '{text}' has no finite value")
    return value


def _number(v: float) -> str:
    return repr(float(v))


class Expressions:
    """One pass over the tree in GenCase's order of execution."""

    def __init__(self) -> None:
        self.names: dict[str, float] = {}
        self.lists: dict[str, etree._Element] = {}

    def constants(self, el: etree._Element) -> None:
        for name, raw in el.attrib.items():
            if name in ("comment", "units_comment"):
                continue
            self.names[name] = evaluate(raw, self.names, f"{_where(el)} {name}")

    def attributes(self, el: etree._Element) -> None:
        for name, raw in el.attrib.items():
            if raw.strip().startswith("#"):
                el.set(name, _number(evaluate(raw, self.names, f"{_where(el)} {name}")))

    def walk(self, el: etree._Element) -> None:
        """el's children in order: constants defined, lists kept, runlists expanded,
        expressions replaced (descending into each child)."""
        k = 0
        while k < len(el):
            c = el[k]
            if not isinstance(c.tag, str):
                k += 1
                continue
            if c.tag == "newvarcte":
                self.constants(c)
            elif c.tag == "list":
                self.lists[c.get("name", "")] = c
                el.remove(c)
                continue
            elif c.tag == "runlist":
                name = c.get("name", "")
                if name not in self.lists:
                    raise ImportFailure(f"{_where(c)}: no <list name='{name}'> before it")
                body = [copy.deepcopy(x) for x in self.lists[name] if isinstance(x.tag, str)]
                el.remove(c)
                for j, x in enumerate(body):
                    el.insert(k + j, x)
                continue  # the list's commands are walked next, with today's constants
            else:
                self.attributes(c)
                if c.tag == "definition" and c.get("dp") is not None:
                    self.names["Dp"] = float(c.get("dp"))
                self.walk(c)
            k += 1


def resolve(root: etree._Element) -> etree._Element:
    """The tree with GenCase's expressions evaluated and its lists run (in place)."""
    Expressions().walk(root)
    return root
