"""Formulas in data files (chain, body and sweep files), read by a whitelist and never evaluated as Python.

A formula is numbers, declared names, + - * / ** and parentheses, a fixed set of functions and
constants, and a number followed by `deg` (degrees). It is parsed by Python's `ast` (parsing runs
no code) and walked node by node: any other construct (attributes, subscripts, calls of anything
else, strings, comprehensions...) is refused, and so are formulas too long or too deep and powers
whose exponent is not a small number (9**9**9 would not finish). The walk builds a sympy
expression (chains) or a float (everything else).
"""

import ast
import math
import re
from typing import Any

import sympy as sp

MAX_LENGTH = 400  # characters
MAX_NODES = 200  # syntax-tree nodes
MAX_EXPONENT = 16  # |exponent| of a power
#: the degree a formula may reach in its names, powers of powers multiplied out ((q**16)**16 is q**256, whose
#: derivatives sympy would work on for minutes); a product's degrees add
MAX_DEGREE = 64
MAX_DIGITS = 40  # of a number literal
FUNCTIONS: dict[str, tuple[Any, Any]] = {
    "sin": (sp.sin, math.sin),
    "cos": (sp.cos, math.cos),
    "tan": (sp.tan, math.tan),
    "asin": (sp.asin, math.asin),
    "acos": (sp.acos, math.acos),
    "atan": (sp.atan, math.atan),
    "sinh": (sp.sinh, math.sinh),
    "cosh": (sp.cosh, math.cosh),
    "tanh": (sp.tanh, math.tanh),
    "sqrt": (sp.sqrt, math.sqrt),
    "exp": (sp.exp, math.exp),
    "log": (sp.log, math.log),
    "abs": (sp.Abs, abs),
}
CONSTANTS = {"pi": (sp.pi, math.pi)}
_DEG = re.compile(r"(\d|\))\s*deg\b")


class FormulaError(ValueError):
    """A formula that is not one; the message says what is wrong (the caller names the file and place)."""


def _number(node):
    value = node.value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FormulaError("only numbers are allowed as constants, not %r" % (value,))
    if isinstance(value, int) and len(str(abs(value))) > MAX_DIGITS:
        raise FormulaError("the number %s... has more than %d digits" % (str(value)[:12], MAX_DIGITS))
    if isinstance(value, float) and not math.isfinite(value):
        raise FormulaError("the number %r is not finite" % value)
    return value


def _small_exponent(node):
    """The exponent of a power: a (signed) number no larger than MAX_EXPONENT in size."""
    sign = 1
    while isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        sign = -sign if isinstance(node.op, ast.USub) else sign
        node = node.operand
    if not isinstance(node, ast.Constant):
        raise FormulaError("an exponent must be a number (x**2, x**0.5), not a formula")
    value = sign * _number(node)
    if abs(value) > MAX_EXPONENT:
        raise FormulaError("the exponent %g is larger than %d" % (value, MAX_EXPONENT))
    return value


def _degree(node, names) -> float:
    """An upper bound of the formula's degree in its names: a name 1, a number 0, sums the largest, products and
    quotients the sum, a power its base's times |exponent|, a function its argument's (0 where a part is not a
    formula: the walk refuses it)."""
    if isinstance(node, ast.Name):
        return 1.0 if node.id in names else 0.0
    if isinstance(node, ast.UnaryOp):
        return _degree(node.operand, names)
    if isinstance(node, ast.BinOp):
        left = _degree(node.left, names)
        if isinstance(node.op, ast.Pow):
            try:
                return left * abs(float(_small_exponent(node.right)))
            except FormulaError:
                return 0.0
        right = _degree(node.right, names)
        return left + right if isinstance(node.op, (ast.Mult, ast.Div)) else max(left, right)
    if isinstance(node, ast.Call) and len(node.args) == 1:
        return _degree(node.args[0], names)
    return 0.0


def parse(text, names, symbolic=True):
    """The value of formula `text`: a sympy expression (symbolic) or a float, with `names` (name ->
    sympy symbol or float) the only names allowed besides the constants and functions."""
    if not isinstance(text, str):
        raise FormulaError("expected a formula, got %r" % (text,))
    if len(text) > MAX_LENGTH:
        raise FormulaError("the formula is longer than %d characters" % MAX_LENGTH)
    source = _DEG.sub(r"\1*pi/180", text.strip())
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError) as exc:
        raise FormulaError(
            "cannot read formula %r (%s)" % (text, exc.msg if isinstance(exc, SyntaxError) else exc)
        ) from None
    if sum(1 for _ in ast.walk(tree)) > MAX_NODES:
        raise FormulaError("the formula has more than %d terms" % MAX_NODES)
    if _degree(tree.body, names) > MAX_DEGREE:
        raise FormulaError(
            "the formula's degree in its names is above %d (powers of powers multiply: (x**16)**16 is x**256): "
            "write it with smaller powers" % MAX_DEGREE
        )
    k = 0 if symbolic else 1

    def walk(node):
        """(the value: sympy or float, its float where it is a number: None where it holds a symbol). Every
        number is computed as a float too, so that a constant too large, too small or undefined (exp(exp(99)),
        a tower of powers, sqrt(-1), log(0), 1/0) is refused here, before sympy would work on it for ever."""
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant):
            value = _number(node)
            if not symbolic:
                return float(value), float(value)
            return (sp.Integer(value) if isinstance(value, int) else sp.Float(value)), float(value)
        if isinstance(node, ast.Name):
            if node.id in names:
                value = names[node.id]
                return value, (None if symbolic else float(value))
            if node.id in CONSTANTS:
                return CONSTANTS[node.id][k], CONSTANTS[node.id][1]
            raise FormulaError("unknown name '%s'" % node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            value, number = walk(node.operand)
            if isinstance(node.op, ast.USub):
                return -value, (None if number is None else -number)
            return value, number
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
            if isinstance(node.op, ast.Pow):
                (base, b), exponent = walk(node.left), _small_exponent(node.right)
                number = None if b is None else _checked(b**exponent)
                if not symbolic:
                    return number, number
                return base ** (sp.Integer(exponent) if float(exponent).is_integer() else sp.Float(exponent)), number
            (a, x), (b, y) = walk(node.left), walk(node.right)
            if isinstance(node.op, ast.Div) and y == 0:
                raise FormulaError("division by zero")
            known = x is not None and y is not None
            if isinstance(node.op, ast.Add):
                return a + b, _checked(x + y) if known else None
            if isinstance(node.op, ast.Sub):
                return a - b, _checked(x - y) if known else None
            if isinstance(node.op, ast.Mult):
                return a * b, _checked(x * y) if known else None
            return a / b, _checked(x / y) if known else None
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in FUNCTIONS
            and len(node.args) == 1
            and not node.keywords
        ):
            argument, x = walk(node.args[0])
            symbolic_function, number_function = FUNCTIONS[node.func.id]
            number = None if x is None else _checked(number_function(x))
            return (symbolic_function(argument) if symbolic else number), number
        raise FormulaError(
            "%s is not allowed in a formula (numbers, names, + - * / **, parentheses and %s)"
            % (_describe(node), ", ".join(sorted(FUNCTIONS)))
        )

    try:
        value, _ = walk(tree)
    except (OverflowError, ZeroDivisionError, ValueError, TypeError) as exc:
        if isinstance(exc, FormulaError):
            raise
        raise FormulaError("formula %r cannot be evaluated (%s)" % (text, exc)) from None
    if symbolic and isinstance(value, sp.Basic) and value.has(sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I):
        raise FormulaError("formula %r gives %s: not a real finite value" % (text, value))
    if not symbolic and (isinstance(value, complex) or not math.isfinite(value)):
        raise FormulaError("formula %r gives %r, not a finite number" % (text, value))
    return value


#: a number a formula may reach on the way (beyond it, a unit error or a tower of powers)
MAX_MAGNITUDE = 1e100


def _checked(x):
    """x, a real finite number of moderate size (MAX_MAGNITUDE); ValueError otherwise."""
    if isinstance(x, complex) or not math.isfinite(x) or abs(x) > MAX_MAGNITUDE:
        raise ValueError("a value of %r on the way: out of range (|x| <= %g, real)" % (x, MAX_MAGNITUDE))
    return x


def _describe(node):
    if isinstance(node, ast.Call):
        name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
        return "calling %s(...)" % name
    return "'%s'" % ast.unparse(node)[:40]
