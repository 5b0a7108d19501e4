# The MoorDyn lines of WEC-Sim's Mooring/MoorDyn example (WEC-Sim_Applications, Apache-2.0; rm3_lines.txt as it
# ships: three catenary chains of 240 m from anchors at 70 m depth to three buoyant points, 40 m from those to the
# spar): the FMU Rm3MoorDyn. Its coupled body 1 is RM3's spar, whose frame (the lines file's attachments are about
# it) is its centre of gravity, 21.29 m below the origin in still water; the FMU's inputs are the motion of the
# origin (the device's planar joint, rm3_moored.yaml). Units: SI.
name: rm3
description: the MoorDyn lines of WEC-Sim's moored RM3 (three catenary chains with buoys, depth 70 m) on the spar
moordyn: rm3_lines.txt
bodies:
  - {id: 1, point: [0.0, 0.0, 0.0], frame: [0.0, 0.0, -21.29]}   # m: still-water positions
