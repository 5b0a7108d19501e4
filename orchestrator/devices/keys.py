"""Every key of a device file, with its unit, its default and what it means: the one place the checks take the keys
and defaults from (devices.spec) and the documentation its table from (`key_table`)."""

from __future__ import annotations

from ..keys import REQUIRED, Key, KeyTable
from .geometry import DEFAULT_SECTORS, PANELS_PER_SIZE

KEYS = [
    Key(
        "top",
        "name",
        "",
        REQUIRED,
        "the device's name (letters, digits, _): its FMUs are `<Name>Device`, `<Name>RegularWave`, `<Name>IrregularWave`",
    ),
    Key("top", "description", "", "", "one line, into the FMUs' description"),
    Key("top", "water", "", {}, "the water: rho, g, depth"),
    Key("top", "bem", "", REQUIRED, "where the BEM data comes from: our solve or a file"),
    Key("top", "bodies", "", REQUIRED, "the bodies, a list"),
    Key("top", "joints", "", REQUIRED, "the joints, a list: a tree from the world"),
    Key("top", "waves", "", {}, "max: the wave FMUs take waves up to this frequency"),
    Key("top", "fit", "", {}, "max: the radiation is fitted up to this frequency at most"),
    Key(
        "top",
        "b2b",
        "",
        True,
        "false: the FMUs model no body-to-body interaction (WEC-Sim's default) and have no b2b parameter; the "
        "interaction's radiation is not fitted (take it when that fit is refused)",
    ),
    Key("top", "accept_fit", "", False, "build FMUs from a fit that misses its tolerance badly (their runs say so)"),
    Key("water", "rho", "kg/m3", 1025.0, "water density"),
    Key("water", "g", "m/s2", 9.81, "gravity"),
    Key("water", "depth", "m", "infinite", "water depth, or infinite"),
    Key("bem", "solve", "", None, "capytaine: our solve of the DOFs the joints move (with frequencies)"),
    Key("bem", "file", "", None, "BEM data someone wrote: a Capytaine NetCDF or a WAMIT .out (instead of solve)"),
    Key("bem", "format", "", "by the suffix", "capytaine or wamit, of the file"),
    Key("bem", "frequencies", "rad/s", None, "{min, max, count}: our solve's grid (at least 10)"),
    Key("bem", "method", "", "indirect", "Capytaine's formulation: indirect or direct (thin parts)"),
    Key("waves", "max", "rad/s", "the grid's end", "the highest wave frequency the wave FMUs take"),
    Key("fit", "max", "rad/s", "where the damping fades", "the highest frequency the radiation is fitted to"),
    Key("body", "name", "", REQUIRED, "the body's name (letters, digits, _; not world)"),
    Key("body", "mesh", "", None, "its hull: a mesh file Capytaine reads (STL, GDF ...), or else geometry"),
    Key(
        "body",
        "geometry",
        "m",
        None,
        "its hull: a primitive {type: cylinder, annulus, disk, sphere, box or profile, ...}",
    ),
    Key("body", "mesh_offset", "m", [0.0, 0.0, 0.0], "the hull moved by this into the still-water frame"),
    Key("body", "fixed", "", False, "held by the seabed: no DOF, no joint (it still diffracts the waves)"),
    Key("body", "mass", "kg", "equilibrium", "its mass, or equilibrium: its buoyancy"),
    Key("body", "center_of_mass", "m", "the hull's centroid", "its centre of mass"),
    Key(
        "body",
        "inertia",
        "kg.m2",
        "none (needed if a joint turns it)",
        "[Ixx, Iyy, Izz] or a 3 x 3 tensor about the centre of mass",
    ),
    Key(
        "body", "reference_point", "m", "the centre of mass", "the point its rotational DOFs turn about in the BEM data"
    ),
    Key("body", "bem_name", "", "its name", "its name in imported BEM data"),
    Key("body", "lid", "m", None, "z < 0 of a lid that removes irregular frequencies (our solve)"),
    Key("body", "refine", "", 0, "times each panel is split in four for our solve (0 to 3)"),
    Key(
        "body",
        "revolve",
        "m",
        "primitives: %d sectors, panels of the largest size / %d" % (DEFAULT_SECTORS, PANELS_PER_SIZE),
        "{sectors, panel}: our solve re-panels a body of revolution",
    ),
    Key("body", "drag", "m2", {}, "{dof: {Cd, area}}: quadratic viscous drag 0.5 rho Cd A |v| v"),
    Key(
        "joint",
        "name",
        "",
        REQUIRED,
        "the joint's name: its position output, and `<name>_rate` (planar, free: `<name>_surge`, `<name>_heave`, ...)",
    ),
    Key(
        "joint",
        "type",
        "",
        REQUIRED,
        "prismatic, revolute, planar (surge, heave, pitch: WEC-Sim's Floating 3DOF) or free (six DOFs: Floating 6DOF)",
    ),
    Key("joint", "parent", "", REQUIRED, "a body's name, or world"),
    Key("joint", "child", "", REQUIRED, "the body it moves"),
    Key(
        "joint", "axis", "", "required for prismatic and revolute", "[x, y, z]: its direction in the still-water frame"
    ),
    Key(
        "joint",
        "origin",
        "m",
        [0.0, 0.0, 0.0],
        "a point of its axis (a revolute joint turns about it; planar, free: the point their rotations turn about)",
    ),
    Key("joint", "stiffness", "N/m or N.m/rad", 0.0, "a spring on the joint"),
    Key("joint", "damping", "N.s/m or N.m.s/rad", 0.0, "a damper on the joint"),
    Key("joint", "limit", "m or rad", None, "|q| <= limit: an inelastic stop (at least 0.001)"),
]


#: the table: sections in the order the documentation shows them
DEVICE = KeyTable(
    KEYS,
    {
        "top": "top level",
        "water": "water",
        "bem": "bem",
        "waves": "waves",
        "fit": "fit",
        "body": "bodies[]",
        "joint": "joints[]",
    },
)
keys, required, default = DEVICE.keys, DEVICE.required, DEVICE.default


def key_table() -> str:
    """The documentation's table of a device file's keys (markdown), and of the primitives' keys."""
    from .geometry import SHAPES

    rows = [DEVICE.markdown(), "", "| geometry type | keys (m) |", "|---|---|"]
    rows += [
        "| `%s` | %s |" % (shape, ", ".join("`%s`" % key for key in shape_keys)) for shape, shape_keys in SHAPES.items()
    ]
    return "\n".join(rows)
