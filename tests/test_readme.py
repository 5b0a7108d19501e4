"""The README documents every FMU variable (unit, causality, start, dependencies, meaning) as built."""
import importlib.util

import pytest

from conftest import REPO

README = (REPO / "README.md").read_text()
_spec = importlib.util.spec_from_file_location("readme_tables", REPO / "tools" / "readme_tables.py")
readme_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(readme_tables)


@pytest.mark.parametrize("name", ["SineWave", "Buoy1DoF", "Buoy2DoF", "Buoy3DoF", "LinearGenerator"])
def test_readme_tables_match_the_fmus(fmus, name):
    section = README.split("#### `%s.fmu`" % name, 1)[1]
    table = readme_tables.variable_table(fmus / ("%s.fmu" % name))
    assert section.lstrip("\n").startswith(table + "\n"), (
        "README's table of %s.fmu is not that of the built FMU: run tools/readme_tables.py" % name)
