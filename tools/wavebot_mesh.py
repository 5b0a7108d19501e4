"""Write blocks/bodies/wavebot.gdf: Sandia's WaveBot hull as WecOptTool defines it (wecopttool.geom.WaveBot:
a cylinder of radius r1 = 0.88 m and height h1 = 0.17 m over a conic frustum down to r2 = 0.35 m over
h2 = 0.37 m, 0.01 m of freeboard), a closed surface of revolution meshed by Capytaine, written as a WAMIT GDF file (quadrilateral panels, which
Capytaine reads without meshio). Lengths m.

    .venv/bin/python tools/wavebot_mesh.py

WecOptTool meshes it with gmsh; this mesh is shared by our body file and by the WecOptTool comparison
(tests/wecopttool_wavebot.py), so that both solve the same panels.
"""

from pathlib import Path

import numpy as np

R1, R2, H1, H2, FREEBOARD = 0.88, 0.35, 0.17, 0.37, 0.01  # m
PANEL = 0.06  # m: the largest panel edge along the profile
AZIMUTHAL = 48  # panels around the axis

OUT = Path(__file__).resolve().parent.parent / "blocks" / "bodies" / "wavebot.gdf"


def profile():
    """The hull's (r, z) outline from the top centre out, down and in to the keel's centre [m], split into panels."""
    corners = [
        (0.0, FREEBOARD),
        (R1, FREEBOARD),
        (R1, FREEBOARD - H1),
        (R2, FREEBOARD - H1 - H2),
        (0.0, FREEBOARD - H1 - H2),
    ]
    points = [corners[0]]
    for (r0, z0), (r1, z1) in zip(corners, corners[1:]):
        n = max(1, int(np.ceil(np.hypot(r1 - r0, z1 - z0) / PANEL)))
        points += [(r0 + (r1 - r0) * k / n, z0 + (z1 - z0) * k / n) for k in range(1, n + 1)]
    return points


def panels():
    """The surface of revolution of the profile: (panels, 4, 3) corners [m], normals out (a triangle at the axis
    repeats a corner, as WAMIT's GDF has it)."""
    angles = 2 * np.pi * np.arange(AZIMUTHAL + 1) / AZIMUTHAL
    out = []
    for (r0, z0), (r1, z1) in zip(profile(), profile()[1:]):
        for a0, a1 in zip(angles, angles[1:]):
            ring = [(r0, a0, z0), (r1, a0, z1), (r1, a1, z1), (r0, a1, z0)]  # walking the profile, then around
            corners = [(r * np.cos(a), r * np.sin(a), z) for r, a, z in ring]
            if r0 == 0.0:
                corners = [corners[0], corners[1], corners[2], corners[2]]
            elif r1 == 0.0:
                corners = [corners[0], corners[1], corners[3], corners[3]]
            out.append(corners)
    return np.array(out)


def main():
    faces = panels()
    lines = ["WaveBot (wecopttool.geom.WaveBot's dimensions), tools/wavebot_mesh.py", "1.0 9.81", "0 0", str(len(faces))]
    lines += [" ".join("%.9f" % (x + 0.0) for x in corner) for face in faces for corner in face]
    OUT.write_text("\n".join(lines) + "\n")

    import capytaine as cpt

    mesh = cpt.load_mesh(str(OUT))
    print("%s: %d panels, volume %.5f m3 (%s), below z = 0 %.5f m3 (%d panels)" % (
        OUT, mesh.nb_faces, mesh.volume, mesh.volumes, mesh.immersed_part().volume, mesh.immersed_part().nb_faces))


if __name__ == "__main__":
    main()
