"""The measured figures the documentation shows: each test or script that measures one records it here, and the end of
each test session (`make test`, `make validate`) writes them into docs/validation/figures.json and into the pages
that show them (both tracked: their diff is what a change did to the figures).

A record is one JSON line in build/validation/figures-<pid>.jsonl: the figure's key (a parametrized test's cases
add theirs in brackets: `regular-heave-amplitude[T=3]`), its value and unit, the tolerance the test asserts, and
what measured it (a test's node id or a script's path). Each pytest-xdist worker writes its own file; `update`
keeps, for each key, the last record, and the figures that this run did not measure.

In a page (docs/**/*.md), `<!-- figure: KEY -->2.6 %<!-- end -->` is the figure's text, rewritten by `update`: its
value, or over the key's cases the largest; `<!-- tolerance: KEY -->...<!-- end -->` its tolerance;
`<!-- figure-sources -->...<!-- end -->` the table of what measured each figure (the comments show nowhere).

    .venv/bin/python tools/figures.py      # build/validation/'s records into figures.json and the pages
"""

import json
import os
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
RECORDS = REPO / "build" / "validation"
DOCS = REPO / "docs"
FIGURES = DOCS / "validation" / "figures.json"
#: a figure's (or its tolerance's) text in a page, between the comments that name it
SPAN = re.compile(r"<!-- (figure|tolerance): ([\w.\-\[\]=,]+) -->(.*?)<!-- end -->")
SOURCES = re.compile(r"<!-- figure-sources -->.*?<!-- end -->", re.DOTALL)
NOT_MEASURED = "not measured (run make validate)"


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
    """Every recorded figure, by key: {"value": ..., "unit": ..., "tolerance": ..., "digits": ..., "source": ...}."""
    figures = {}
    for path in sorted(RECORDS.glob("figures-*.jsonl"), key=lambda p: p.stat().st_mtime):
        for line in path.read_text().splitlines():
            entry = json.loads(line)
            figures[entry.pop("key")] = entry
    return figures


def text(value: float, unit: str, digits: int = 2) -> str:
    """A figure as a page shows it: `digits` significant digits and its unit (0 as 0)."""
    style = "#.%de" % (digits - 1) if value != 0 and not 1e-3 <= abs(value) < 1e5 else "#.%dg" % digits
    number = "0" if value == 0 else format(value, style).rstrip(".").replace("e-0", "e-").replace("e+0", "e")
    return number + ("" if not unit else (" %" if unit == "%" else " " + unit))


def show(figures: dict, key: str, field: str = "value") -> str:
    """The page's text for `key` (or, over its cases `key[...]`, the largest) from `figures`, or NOT_MEASURED."""
    cases = [f for k, f in figures.items() if k == key or k.startswith(key + "[")]
    if not cases or any(f[field] is None for f in cases):
        return NOT_MEASURED
    worst = max(cases, key=lambda f: abs(f[field]))
    return text(worst[field], worst["unit"], worst.get("digits", 2))


def span_text(figures: dict, match: re.Match) -> str:
    """The text of a SPAN match: its figure's value, or its tolerance."""
    return show(figures, match.group(2), "value" if match.group(1) == "figure" else "tolerance")


def sources_table(figures: dict) -> str:
    """What measured each figure (parametrized cases and keys' cases together)."""
    pairs = sorted({(key.split("[")[0], f["source"].split("[")[0]) for key, f in figures.items()})
    return "\n".join(["| figure | measured by |", "|---|---|"] + ["| `%s` | `%s` |" % pair for pair in pairs])


def write_pages(figures: dict, docs: Path = DOCS) -> list[Path]:
    """Rewrite every figure, tolerance and sources table in the pages under `docs`; the pages changed."""

    def span(match: re.Match) -> str:
        return "<!-- %s: %s -->%s<!-- end -->" % (match.group(1), match.group(2), span_text(figures, match))

    changed = []
    for page in sorted(docs.rglob("*.md")):
        before = page.read_text()
        after = SPAN.sub(span, before)
        after = SOURCES.sub(lambda _: "<!-- figure-sources -->\n\n%s\n\n<!-- end -->" % sources_table(figures), after)
        if after != before:
            page.write_text(after)
            changed.append(page)
    return changed


def update(out: Path = FIGURES, docs: Path = DOCS) -> dict:
    """The recorded figures (each rounded to the digits it is shown with) into `out`, over its earlier ones, and
    into the pages under `docs`."""
    figures = json.loads(out.read_text()) if out.is_file() else {}
    for key, entry in gathered().items():
        entry["value"] = float(format(entry["value"], ".%dg" % entry["digits"]))
        figures[key] = entry
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(dict(sorted(figures.items())), indent=1) + "\n")
    write_pages(figures, docs)
    return figures


if __name__ == "__main__":
    print("%d figures in %s and the pages" % (len(update()), FIGURES.relative_to(REPO)), file=sys.stderr)
