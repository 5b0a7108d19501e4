"""YAML loading that remembers line numbers, and strict key checking with suggestions.

Input is bounded: a regular file of at most MAX_BYTES, UTF-8 (or UTF-16/32 with a byte-order mark),
at most MAX_ALIASES alias references, MAX_NODES nodes and MAX_EXPANDED nodes once the aliases are
expanded (an alias bomb is refused before it is expanded). Numbers follow YAML 1.2 as users write them: `1e-3` and `1e4` are floats (PyYAML's YAML 1.1
resolver reads them as strings); integers longer than MAX_DIGITS digits are refused.
"""

import codecs
import difflib
import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

from .errors import UserError


class LineDict(dict):
    """A mapping that knows the line of each of its keys (1-based)."""

    line: int = 0
    key_lines: dict[Any, int] | None = None

    def line_of(self, key: Any) -> int:
        return (self.key_lines or {}).get(key, self.line)


class LineList(list):
    """A sequence that knows the line of each item (1-based)."""

    line: int = 0
    item_lines: list[int] | None = None

    def line_of(self, index: int) -> int:
        lines = self.item_lines or []
        return lines[index] if index < len(lines) else self.line


MAX_BYTES = 4 * 1024 * 1024  # of a YAML file
MAX_ALIASES = 1000
MAX_NODES = 200_000  # nodes written in the file
MAX_EXPANDED = 1_000_000  # nodes once every alias is expanded
MAX_DIGITS = 100  # of an integer literal
_BOMS = [
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF8, "utf-8-sig"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
]
#: YAML 1.2 core schema floats (and PyYAML's .inf/.nan spellings)
_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                            |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""",
    re.X,
)


class _Loader(yaml.SafeLoader):
    """SafeLoader with bounded aliases and nodes."""

    def __init__(self, stream):
        super().__init__(stream)
        self._aliases = 0
        self._nodes = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    "more than %d aliases (*name): the file is refused "
                    "as an alias bomb; write the values out" % MAX_ALIASES,
                    self.peek_event().start_mark,
                )
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise yaml.composer.ComposerError(
                None, None, "more than %d nodes" % MAX_NODES, self.peek_event().start_mark
            )
        return super().compose_node(parent, index)

    def compose_document(self):
        node = super().compose_document()
        weights = {}

        def weight(n):  # nodes of n with its aliases expanded (each anchored node counted once per use)
            if id(n) not in weights:
                if isinstance(n, yaml.SequenceNode):
                    total = 1 + sum(weight(c) for c in n.value)
                elif isinstance(n, yaml.MappingNode):
                    total = 1 + sum(weight(k) + weight(v) for k, v in n.value)
                else:
                    total = 1
                weights[id(n)] = total
                if total > MAX_EXPANDED:
                    raise yaml.composer.ComposerError(
                        None,
                        None,
                        "its aliases (*name) expand to more than %d values: "
                        "the file is refused as an alias bomb; write the values out" % MAX_EXPANDED,
                        n.start_mark,
                    )
            return weights[id(n)]

        if node is not None:
            weight(node)
        return node


def _construct_int(loader, node):
    digits = re.sub(r"[^0-9a-fA-F]", "", loader.construct_scalar(node))
    if len(digits) > MAX_DIGITS:
        raise yaml.constructor.ConstructorError(
            None, None, "a number of %d digits is out of range" % len(digits), node.start_mark
        )
    return yaml.constructor.SafeConstructor.construct_yaml_int(loader, node)


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)


def _construct_mapping(loader, node):
    loader.flatten_mapping(node)
    out = LineDict()
    out.line = node.start_mark.line + 1
    out.key_lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, (list, dict)):
            raise yaml.constructor.ConstructorError(
                None,
                None,
                "a key must be a name or a number, not a %s" % ("list" if isinstance(key, list) else "mapping"),
                key_node.start_mark,
            )
        if key in out:
            raise yaml.constructor.ConstructorError(None, None, "duplicate key %r" % (key,), key_node.start_mark)
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = key_node.start_mark.line + 1
    return out


def _construct_sequence(loader, node):
    out = LineList(loader.construct_object(child, deep=True) for child in node.value)
    out.line = node.start_mark.line + 1
    out.item_lines = [child.start_mark.line + 1 for child in node.value]
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def resolved_file(folder, name) -> Path | None:
    """The file an input file names (relative to `folder`), resolved; None for a name that is no file's: not a string,
    a NUL in it, a loop of symbolic links, a name too long (each caller then says "not found" with its line)."""
    if not isinstance(name, str) or "\0" in name:
        return None
    try:
        return (Path(folder) / name).resolve()
    except (RuntimeError, OSError):  # a symlink loop raises RuntimeError before Python 3.13
        return None


def check_regular(path, max_bytes, what="the file"):
    """Refuse (UserError) a path that is not a regular file of at most max_bytes: a FIFO or a device would
    block or never end."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise UserError(path, 0, "", "file not found") from None
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read %s: %s" % (what, exc.strerror)) from None
    if not stat.S_ISREG(st.st_mode):
        raise UserError(path, 0, "", "not a regular file (a folder, a device or a pipe); give a file")
    if st.st_size > max_bytes:
        raise UserError(
            path,
            0,
            "",
            "%s has %d bytes, more than the %d allowed; is it the right file?" % (what, st.st_size, max_bytes),
        )


def read_text(path, max_bytes=MAX_BYTES):
    """A text file's content: a regular file of at most max_bytes, UTF-8 or UTF-16/32 with a byte-order
    mark; anything else is a UserError naming the fix."""
    check_regular(path, max_bytes)
    try:
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)
    except FileNotFoundError:
        raise UserError(path, 0, "", "file not found") from None
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read the file: %s" % exc.strerror) from None
    if len(data) > max_bytes:
        raise UserError(path, 0, "", "the file has more than the %d bytes allowed" % max_bytes)
    encoding = next((enc for bom, enc in _BOMS if data.startswith(bom)), "utf-8")
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise UserError(
            path,
            line,
            "",
            "not %s text (byte 0x%02x at offset %d); save the file as UTF-8"
            % (encoding.upper().replace("-SIG", ""), data[exc.start], exc.start),
        ) from None
    if "\x00" in text:
        raise UserError(
            path,
            text[: text.index("\x00")].count("\n") + 1,
            "",
            "the file holds a NUL character: it is not a text file (or it was damaged); save it as UTF-8 text",
        )
    return text.lstrip("\ufeff")


def load_yaml(path: Any) -> Any:
    """Parse a YAML file into LineDict/LineList; syntax errors become UserError."""
    text = read_text(path)
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 0
        problem = exc.problem or str(exc)
        if isinstance(exc, (yaml.constructor.ConstructorError, yaml.composer.ComposerError)):
            raise UserError(path, line, "", "YAML: %s" % problem) from None
        raise UserError(
            path, line, "", "YAML syntax error: %s; fix the indentation or quoting there" % problem
        ) from None
    except yaml.YAMLError as exc:
        raise UserError(path, 0, "", "YAML error: %s" % exc) from None
    except RecursionError:
        raise UserError(path, 0, "", "the YAML is nested too deeply") from None
    return data


def as_document(value: Any) -> Any:
    """A plain mapping or list (a system given in Python) as load_yaml returns a file: LineDict and LineList,
    every line 0 (messages then name the place by its keys)."""
    if isinstance(value, dict):
        doc = LineDict()
        for key, item in value.items():
            doc[key] = as_document(item)
        return doc
    if isinstance(value, (list, tuple)):
        return LineList(as_document(item) for item in value)
    return value


def suggest(name: Any, choices: Any) -> str:
    """' (did you mean X?)' for the nearest choice, or ''."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.5)
    return " (did you mean '%s'?)" % close[0] if close else ""


def require_mapping(path: Any, node: Any, where: str, parent: Any = None, key: Any = None) -> Any:
    if not isinstance(node, dict):
        line = parent.line_of(key) if parent is not None and hasattr(parent, "line_of") else 0
        raise UserError(path, line, where, "must be a mapping (key: value lines)")
    return node


def check_keys(path: Any, node: Any, where: str, allowed: Any, required: Any = ()) -> None:
    """Refuse unknown keys (suggesting the nearest allowed one) and missing required ones."""
    for key in node:
        if key not in allowed:
            raise UserError(
                path,
                node.line_of(key),
                where,
                "unknown key '%s'%s; allowed keys: %s" % (key, suggest(key, allowed), ", ".join(sorted(allowed))),
            )
    for key in required:
        if key not in node:
            raise UserError(path, getattr(node, "line", 0), where, "missing required key '%s'" % key)
