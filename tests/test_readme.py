"""The README and the documentation site: the two commands do what they say, and the site's generated parts come
from the one place that defines each (the built FMUs, orchestrator/devices/keys.py, the argument parser)."""
from conftest import REPO, figures, script, tool

README = (REPO / "README.md").read_text()


def _hooks():
    return script(REPO / "docs" / "hooks.py")


def test_the_sites_generated_parts_come_from_their_sources(fmus):
    """The FMU page's tables are the built FMUs' (every table the page asks for), the file formats' key tables are
    orchestrator/keys.py's and devices/keys.py's (the checks take their keys from them), the command page holds every
    subcommand's help; no marker is left."""
    from orchestrator.devices.keys import key_table
    hooks = _hooks()
    tables = tool("fmu_tables")
    page = (REPO / "docs" / "reference" / "fmus.md").read_text()
    asked = [line.split(":")[1].strip(" ->") for line in page.splitlines() if line.startswith("<!-- fmu-table:")]
    written = hooks.on_page_markdown(page, None, None, None)
    assert len(asked) >= 12 and "<!--" not in written
    for name in asked:
        assert tables.variable_table(fmus / ("%s.fmu" % name)) in written, name
    devices = hooks.on_page_markdown((REPO / "docs" / "user-guide" / "devices.md").read_text(), None, None, None)
    assert key_table() in devices
    from orchestrator import keys
    from orchestrator.cosim.system import SYSTEM_KEYS
    files = hooks.on_page_markdown((REPO / "docs" / "user-guide" / "files.md").read_text(), None, None, None)
    for table in (SYSTEM_KEYS, keys.CHAIN, keys.BODY, keys.SWEEP, keys.MOORING):
        assert table.markdown() in files
    assert "| experiment | `step_size` | s | `0.001` |" in files   # the experiment's rows from its one definition
    cli = hooks.on_page_markdown((REPO / "docs" / "reference" / "cli.md").read_text(), None, None, None)
    for sub in ("run", "validate", "sweep", "power-matrix", "aep", "optimize", "build", "export", "import"):
        assert "## `orchestrator %s`" % sub in cli and "usage: orchestrator %s" % sub in cli, sub


def test_the_two_commands_do_what_the_readme_says():
    """`make run` sets up, builds and reproduces the paper; `make test` sets up, builds and runs the tests (and
    builds the site); CI runs `make test` (as .ci/run says)."""
    import re
    make = (REPO / "Makefile").read_text()

    def recipe(target):
        m = re.search(r"^%s:([^\n]*)\n((?:\t[^\n]*\n)*)" % target, make, re.M)
        assert m, "Makefile has no target %s" % target
        return m.group(1).split(), m.group(2)
    run_deps, run_body = recipe("run")
    test_deps, test_body = recipe("test")
    build_deps, build_body = recipe("build")
    assert "paper-fmus" in run_deps and "orchestrator paper" in run_body
    paper_deps, paper_body = recipe("paper-fmus")
    assert "orchestrator build" in paper_body and "paper_cylinder.yaml" in paper_body and "$(STAMP)" in paper_deps
    assert "build" in test_deps and "docs-check" in test_deps and "pytest" in test_body and "--nbmake" in test_body
    assert "orchestrator build" in build_body and "$(STAMP)" in build_deps
    assert "make test" in (REPO / ".ci" / "run").read_text()
    setup = README.split("## Set-up", 1)[1].split("\n## ", 1)[0]
    assert "make run" in setup and "make test" in setup
    assert len(README.splitlines()) <= 60   # one screen, the rest in the site


def test_every_figure_the_pages_show_was_measured_and_is_the_measured_one(tmp_path):
    """Each figure and tolerance a page shows (docs/**/*.md) is one a test or script recorded (docs/validation/
    figures.json), as tools/figures.py writes it: a figure typed by hand, or one no test measures, fails."""
    import json
    import shutil
    measured = json.loads(figures.FIGURES.read_text())
    shown = [(page, match) for page in sorted((REPO / "docs").rglob("*.md"))
             for match in figures.SPAN.finditer(page.read_text())]
    assert len(shown) >= 100
    never = ["%s: %s" % (page.relative_to(REPO), match.group(2)) for page, match in shown
             if figures.span_text(measured, match) == figures.NOT_MEASURED]
    assert not never, never
    copy = tmp_path / "docs"
    shutil.copytree(REPO / "docs", copy, ignore=shutil.ignore_patterns("*.png", "*.ipynb"))
    assert figures.write_pages(measured, copy) == []   # the pages already hold what the file says
