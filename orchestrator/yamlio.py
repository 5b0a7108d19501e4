"""YAML loading that remembers line numbers, and strict key checking with suggestions."""
import difflib

import yaml

from .errors import UserError


class LineDict(dict):
    """A mapping that knows the line of each of its keys (1-based)."""
    line = 0
    key_lines = None

    def line_of(self, key):
        return (self.key_lines or {}).get(key, self.line)


class LineList(list):
    """A sequence that knows the line of each item (1-based)."""
    line = 0
    item_lines = None

    def line_of(self, index):
        lines = self.item_lines or []
        return lines[index] if index < len(lines) else self.line


class _Loader(yaml.SafeLoader):
    pass


def _construct_mapping(loader, node):
    loader.flatten_mapping(node)
    out = LineDict()
    out.line = node.start_mark.line + 1
    out.key_lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, "duplicate key %r" % (key,), key_node.start_mark)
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


def load_yaml(path):
    """Parse a YAML file into LineDict/LineList; syntax errors become UserError."""
    try:
        text = open(path, encoding="utf-8").read()
    except FileNotFoundError:
        raise UserError(path, 0, "", "file not found") from None
    except OSError as exc:
        raise UserError(path, 0, "", "cannot read the file: %s" % exc.strerror) from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 0
        problem = exc.problem or str(exc)
        raise UserError(path, line, "", "YAML syntax error: %s; fix the indentation or quoting there"
                        % problem) from None
    except yaml.YAMLError as exc:
        raise UserError(path, 0, "", "YAML error: %s" % exc) from None
    return data


def suggest(name, choices):
    """' (did you mean X?)' for the nearest choice, or ''."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.5)
    return " (did you mean '%s'?)" % close[0] if close else ""


def require_mapping(path, node, where, parent=None, key=None):
    if not isinstance(node, dict):
        line = parent.line_of(key) if parent is not None and hasattr(parent, "line_of") else 0
        raise UserError(path, line, where, "must be a mapping (key: value lines)")
    return node


def check_keys(path, node, where, allowed, required=()):
    """Refuse unknown keys (suggesting the nearest allowed one) and missing required ones."""
    for key in node:
        if key not in allowed:
            raise UserError(path, node.line_of(key), where,
                            "unknown key '%s'%s; allowed keys: %s"
                            % (key, suggest(key, allowed), ", ".join(sorted(allowed))))
    for key in required:
        if key not in node:
            raise UserError(path, getattr(node, "line", 0), where,
                            "missing required key '%s'" % key)
