"""The README documents every FMU variable with its unit and causality, and the two set-up commands."""
import pytest
from fmpy import read_model_description

from conftest import REPO

README = (REPO / "README.md").read_text()


@pytest.mark.parametrize("name", ["SineWave", "Buoy1DoF", "Buoy2DoF", "Buoy3DoF", "LinearGenerator"])
def test_readme_lists_every_variable(fmus, name):
    section = README.split("#### `%s.fmu`" % name, 1)[1].split("####", 1)[0]
    md = read_model_description(str(fmus / ("%s.fmu" % name)))
    for v in md.modelVariables:
        row = "| `%s` | %s | %s |" % (v.name, v.unit or "-", v.causality)
        assert row in section, "README lacks %s.%s (%s)" % (name, v.name, row)


def test_readme_gives_the_two_commands():
    assert "make run" in README and "make test" in README
