"""The validation page's measured figures: each test or script that measures one records it here, and the end of each
test session (`make test`, `make validate`) writes them into docs/validation/figures.json (tracked: its diff shows
what a change did to the figures), which the site's pages read (`<!-- figure: KEY -->`, docs/hooks.py).

A record is one JSON line in build/validation/figures-<pid>.jsonl: the figure's key (a parametrized test's cases
add theirs in brackets: `regular-heave-amplitude[T=3.0]`), its value and unit, the tolerance the test asserts, and
what measured it (a test's node id or a script's path). Each pytest-xdist worker writes its own file; `gather`
keeps, for each key, the last record. A page's `<!-- figure: KEY -->` shows the value, or over a key's cases the
largest; `<!-- tolerance: KEY -->` the tolerance.

    .venv/bin/python tools/figures.py      # write build/validation/'s records into docs/validation/figures.json
"""

import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
RECORDS = REPO / "build" / "validation"
PAGE_FIGURES = REPO / "docs" / "validation" / "figures.json"


def record(key: str, value: float, unit: str, source: str, tolerance: float | None = None, digits: int = 2) -> None:
    """Record figure `key` as measured: `value` in `unit` ("%" for a percentage, "" for a ratio), the `tolerance`
    asserted on it (same unit), `source` what measured it; shown with `digits` significant digits."""
    RECORDS.mkdir(parents=True, exist_ok=True)
    line = json.dumps({"key": key, "value": float(value), "unit": unit, "tolerance": tolerance, "digits": digits,
                       "source": source})
    with open(RECORDS / ("figures-%d.jsonl" % os.getpid()), "a") as out:
        out.write(line + "\n")


def clear() -> None:
    """Forget the records of earlier runs (at the start of a test session)."""
    for path in RECORDS.glob("figures-*.jsonl"):
        path.unlink()


def gathered() -> dict:
    """Every recorded figure, by key: {"value": ..., "unit": ..., "tolerance": ..., "source": ...}."""
    figures = {}
    for path in sorted(RECORDS.glob("figures-*.jsonl"), key=lambda p: p.stat().st_mtime):
        for line in path.read_text().splitlines():
            entry = json.loads(line)
            figures[entry.pop("key")] = entry
    return figures


def update(page: Path = PAGE_FIGURES) -> dict:
    """Write the recorded figures (each rounded to the digits it is shown with) into `page`, over its earlier ones."""
    figures = json.loads(page.read_text()) if page.is_file() else {}
    for key, entry in gathered().items():
        entry["value"] = float(format(entry["value"], ".%dg" % entry["digits"]))
        figures[key] = entry
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text(json.dumps(dict(sorted(figures.items())), indent=1) + "\n")
    return figures


def text(value: float, unit: str, digits: int = 2) -> str:
    """A figure as a page shows it: `digits` significant digits and its unit (0 as 0)."""
    number = "0" if value == 0 else format(value, "#.%dg" % digits).rstrip(".").replace("e-0", "e-").replace("e+0", "e")
    return number + ("" if not unit else (" %" if unit == "%" else " " + unit))


def show(figures: dict, key: str, field: str = "value") -> str:
    """The page's text for `key` (or, over its cases `key[...]`, the largest) from `figures` (gathered)."""
    cases = [f for k, f in figures.items() if k == key or k.startswith(key + "[")]
    if not cases or any(f[field] is None for f in cases):
        raise KeyError("figure %s (its %s) has not been measured: run `make validate`" % (key, field))
    worst = max(cases, key=lambda f: abs(f[field]))
    return text(worst[field], worst["unit"], worst.get("digits", 2))


if __name__ == "__main__":
    print("%d figures in %s" % (len(update()), PAGE_FIGURES.relative_to(REPO)), file=sys.stderr)
