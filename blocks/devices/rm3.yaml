# DOE Reference Model 3 (RM3): a float sliding on a spar with a heave plate, the PTO on their relative
# heave. WEC-Sim's geometry (wecsim/README.md: Apache-2.0, WEC-Sim), our own Capytaine solve of both
# bodies together. Units: SI (m, kg, kg.m2, rad/s).
name: rm3
description: DOE Reference Model 3, float and spar (WEC-Sim's geometry), our Capytaine solve; joints spar_z (spar heave) and stroke (float relative to spar)
water: {rho: 1000.0, g: 9.81, depth: infinite}
bem:
  solve: capytaine
  # the STLs' panels (up to 5 m fan triangles over the spar's 0.1 m thin heave plate) are re-panelled: both bodies
  # are bodies of revolution, their meridians cut out of the STLs and revolved (revolve: 96 sectors, panels of at
  # most 0.5 m along the meridian, finest at its corners; 21 216 panels, solved with the symmetry in 84 s), and
  # Capytaine's direct method (the potential's formulation) takes the thin plate. 0.2-2.0 rad/s (periods 3.1-31 s).
  method: direct
  frequencies: {min: 0.2, max: 2.0, count: 16}
# the float's heave damping passes Haskind within 0.2 % up to 1.52 rad/s; from 1.64 to 1.76 rad/s it is 8 % off
# WAMIT's, a resonance of the 4 cm gap between float and spar that a lid does not move: the radiation is fitted,
# and the wave FMUs take waves, up to 1.25 rad/s (periods from 5 s)
fit: {max: 1.25}
waves: {max: 1.25}
bodies:
  - name: float
    mesh: wecsim/rm3_float.stl
    mesh_offset: [0.0, 0.0, -0.72]      # m: the STL is about the centre of gravity
    center_of_mass: [0.0, 0.0, -0.72]
    mass: equilibrium                    # about 727 t
    inertia: [20907301.0, 21306090.66, 37085481.11]   # kg.m2 about the centre of mass
    bem_name: rm3_float
    revolve: {sectors: 96, panel: 0.5}   # m
  - name: spar
    mesh: wecsim/rm3_plate.stl
    mesh_offset: [0.0, 0.0, -21.29]
    center_of_mass: [0.0, 0.0, -21.29]
    mass: equilibrium                    # about 878 t
    inertia: [94419614.57, 94407091.24, 28542224.82]
    bem_name: rm3_spar
    revolve: {sectors: 96, panel: 0.5}   # the same sectors as the float: the two keep one symmetry
joints:
  - {name: spar_z, type: prismatic, parent: world, child: spar, axis: [0, 0, 1]}
  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}   # the PTO's joint
