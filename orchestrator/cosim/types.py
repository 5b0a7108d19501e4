"""FMI variable types (2.0 and 3.0): families, start values from text, the connections the master allows.

Every FMI type belongs to a family: Real (FMI 2.0 Real, FMI 3.0 Float64 and Float32), Integer (Integer, Int8 to
UInt64), Boolean, String, Enumeration, Binary, Clock. A connection converts as FMI and SSP allow without losing
information: within a family (an Integer into a narrower one is checked against its range at run time), an
Integer or a Boolean into a Real, an Enumeration into an Integer and back (by value). Others are refused.
"""

import math
import re
from typing import Any

#: a number written in decimal digits (ASCII), as YAML and CSV write them
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")

FAMILY = {
    "Real": "Real",
    "Float64": "Real",
    "Float32": "Real",
    "Integer": "Integer",
    "Int8": "Integer",
    "UInt8": "Integer",
    "Int16": "Integer",
    "UInt16": "Integer",
    "Int32": "Integer",
    "UInt32": "Integer",
    "Int64": "Integer",
    "UInt64": "Integer",
    "Boolean": "Boolean",
    "String": "String",
    "Enumeration": "Enumeration",
    "Binary": "Binary",
    "Clock": "Clock",
}
#: the range of each integer type (FMI 2.0 Integer is a C int)
INTEGER_RANGE = {
    "Integer": (-(2**31), 2**31 - 1),
    "Int8": (-(2**7), 2**7 - 1),
    "UInt8": (0, 2**8 - 1),
    "Int16": (-(2**15), 2**15 - 1),
    "UInt16": (0, 2**16 - 1),
    "Int32": (-(2**31), 2**31 - 1),
    "UInt32": (0, 2**32 - 1),
    "Int64": (-(2**63), 2**63 - 1),
    "UInt64": (0, 2**64 - 1),
}
#: source family -> the target families it may drive
CONNECTABLE = {
    "Real": {"Real"},
    "Integer": {"Integer", "Real", "Enumeration"},
    "Boolean": {"Boolean", "Real"},
    "Enumeration": {"Enumeration", "Integer"},
    "String": {"String"},
    "Binary": {"Binary"},
    "Clock": set(),
}


def family(fmi_type: str) -> str:
    return FAMILY.get(fmi_type, fmi_type)


def can_connect(source: Any, target: Any) -> bool:
    """Whether an output of FMI type `source` may drive an input of type `target` (see the module docstring)."""
    return family(target) in CONNECTABLE.get(family(source), set())


def convert(value, target):
    """A source's value as the target type takes it; ValueError when an integer does not fit."""
    kind = family(target)
    if kind == "Real":
        return float(value)
    if kind in ("Integer", "Enumeration"):
        value = int(value)
        lo, hi = INTEGER_RANGE.get(target, INTEGER_RANGE["Int64"])
        if not lo <= value <= hi:
            raise ValueError("%d does not fit in %s [%d, %d]" % (value, target, lo, hi))
        return value
    if kind == "Boolean":
        return bool(value)
    return value


def from_text(text: str, fmi_type: str, items: Any = None) -> Any:
    """A value written as text (--set, a CSV cell, an SSP attribute) as the FMI type takes it; ValueError naming
    what was expected."""
    kind = family(fmi_type)
    text = str(text).strip()
    if kind == "Boolean":
        words = {"true": True, "false": False, "1": True, "0": False}
        if text.lower() not in words:
            raise ValueError("expected true or false (Boolean), got %r" % text)
        return words[text.lower()]
    if kind == "Real":
        if not _DECIMAL.fullmatch(text):  # float() also takes '1_0' and other scripts' digits
            raise ValueError("expected a number (%s) in decimal digits, got %r" % (fmi_type, text))
        return float(text)
    if kind in ("Integer", "Enumeration"):
        if kind == "Enumeration" and items and text in items:
            return items[text]
        try:
            if not _DECIMAL.fullmatch(text):
                raise ValueError(text)
            number = float(text) if not re.fullmatch(r"[+-]?[0-9]+", text) else int(text)
        except ValueError:
            names = " or an item: %s" % ", ".join(items) if items else ""
            raise ValueError("expected a whole number (%s)%s, got %r" % (fmi_type, names, text)) from None
        return number
    if kind == "Binary":
        try:
            return bytes.fromhex(text)
        except ValueError:
            raise ValueError("expected hexadecimal bytes (Binary), got %r" % text) from None
    return text


def check_value(value: Any, fmi_type: str, items: Any = None) -> Any:
    """A start value (from YAML, or from_text) checked against the FMI type; ValueError naming the expected one.
    Returns the value as the FMU takes it."""
    kind = family(fmi_type)
    if kind == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError("expected a number (%s), got %r" % (fmi_type, value))
        if not math.isfinite(value):
            raise ValueError("%r is not a finite number" % (value,))
        return float(value)
    if kind in ("Integer", "Enumeration"):
        if kind == "Enumeration" and isinstance(value, str):
            if items and value in items:
                return items[value]
            raise ValueError("%r is not an item of the enumeration (%s)" % (value, ", ".join(items or ())))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
            raise ValueError(
                "expected a whole number (%s)%s, got %r"
                % (fmi_type, " or an item name (%s)" % ", ".join(items) if items else "", value)
            )
        value = int(value)
        lo, hi = INTEGER_RANGE.get(fmi_type, INTEGER_RANGE["Int64"])
        if kind == "Integer" and not lo <= value <= hi:
            raise ValueError("%d is outside the range of %s [%d, %d]" % (value, fmi_type, lo, hi))
        if kind == "Enumeration" and items and value not in items.values():
            raise ValueError(
                "%d is not a value of the enumeration (%s)" % (value, ", ".join("%s = %d" % kv for kv in items.items()))
            )
        return value
    if kind == "Boolean":
        if not isinstance(value, bool):
            raise ValueError("expected true or false (Boolean), got %r" % (value,))
        return value
    if kind == "Binary":
        if isinstance(value, (bytes, bytearray)):
            return bytes(value)
        if isinstance(value, str):
            return from_text(value, fmi_type)
        raise ValueError("expected hexadecimal bytes as text (Binary), got %r" % (value,))
    if kind == "String":
        if not isinstance(value, str):
            raise ValueError("expected a text (String), got %r" % (value,))
        return value
    raise ValueError("a %s variable takes no start value here" % fmi_type)


def csv_text(value: Any) -> str:
    """A recorded value in a CSV cell: numbers as Python writes them, Booleans 1/0, Binary as hex."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, (bytes, bytearray)):
        return bytes(value).hex()
    if isinstance(value, str):
        return '"%s"' % value.replace('"', '""') if any(c in value for c in ',"\n\r') else value
    if value is None:
        return ""
    return repr(value)


def to_json(value: Any) -> Any:
    """A held value in a checkpoint (JSON): bytes as {'hex': ...}."""
    return {"hex": bytes(value).hex()} if isinstance(value, (bytes, bytearray)) else value


def from_json(value):
    return bytes.fromhex(value["hex"]) if isinstance(value, dict) and "hex" in value else value
