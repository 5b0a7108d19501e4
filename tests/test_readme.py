"""The README documents every FMU variable (unit, causality, start, dependencies, meaning) as built."""
import importlib.util

import pytest
from conftest import REPO

README = (REPO / "README.md").read_text()
_spec = importlib.util.spec_from_file_location("readme_tables", REPO / "tools" / "readme_tables.py")
readme_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(readme_tables)


@pytest.mark.parametrize("name", ["SineWave", "Buoy1DoF", "Buoy2DoF", "Buoy3DoF", "LinearGenerator", "PaperCylinderBuoy",
                                  "PaperCylinderRegularWave", "PaperCylinderIrregularWave", "LinearPTO", "RotaryPTO",
                                  "Rm3WamitDevice", "Rm3WamitRegularWave"])
def test_readme_tables_match_the_fmus(fmus, name):
    section = README.split("#### `%s.fmu`" % name, 1)[1]
    table = readme_tables.variable_table(fmus / ("%s.fmu" % name))
    assert section.lstrip("\n").startswith(table + "\n"), (
        "README's table of %s.fmu is not that of the built FMU: run tools/readme_tables.py" % name)


def test_the_two_commands_do_what_the_readme_says():
    """`make run` sets up, builds and reproduces the paper; `make test` sets up, builds and runs the tests;
    CI runs `make test` (as .ci/run says)."""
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
    assert "build" in test_deps and "pytest" in test_body
    assert "orchestrator build" in build_body and "$(STAMP)" in build_deps
    assert "make test" in (REPO / ".ci" / "run").read_text()
    setup = README.split("## Set-up", 1)[1].split("\n## ", 1)[0]
    assert "make run" in setup and "make test" in setup


def test_the_readme_lists_every_device_key_from_the_one_place_that_defines_them():
    """The table of a device file's keys is orchestrator/devices/keys.py's (where devices.spec takes its keys and
    defaults from)."""
    from orchestrator.devices.keys import key_table
    assert key_table() in README, "README's device-key table is not keys.py's: run tools/readme_tables.py"
