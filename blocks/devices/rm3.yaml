# DOE Reference Model 3 (RM3): a float sliding on a spar with a heave plate, the PTO on their relative
# heave. WEC-Sim's geometry (wecsim/README.md: Apache-2.0, WEC-Sim), our own Capytaine solve of both
# bodies together. Units: SI (m, kg, kg.m2, rad/s).
name: rm3
description: DOE Reference Model 3, float and spar (WEC-Sim's geometry), our Capytaine solve; joints spar_z (spar heave) and stroke (float relative to spar)
water: {rho: 1000.0, g: 9.81, depth: infinite}
bem:
  solve: capytaine
  # the spar's heave plate is 0.1 m thin under panels up to 5 m: Capytaine's direct method and the spar's panels
  # split in 16 (refine: 2, 5296 panels) are what it takes for its added mass and excitation (within 3-5 % of
  # WAMIT's); its small heave damping stays 30 % low. 0.2-2.0 rad/s (periods 3.1-31 s): the 516-panel float
  # has too few panels per wavelength above.
  method: direct
  frequencies: {min: 0.2, max: 2.0, count: 16}
# above 1.25 rad/s the float's data fails Haskind (a resonance in the 4 cm gap between float and spar, 1.3-1.4
# rad/s): the radiation is fitted, and the wave FMUs take waves, up to 1.25 rad/s (periods from 5 s)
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
  - name: spar
    mesh: wecsim/rm3_plate.stl
    mesh_offset: [0.0, 0.0, -21.29]
    center_of_mass: [0.0, 0.0, -21.29]
    mass: equilibrium                    # about 878 t
    inertia: [94419614.57, 94407091.24, 28542224.82]
    bem_name: rm3_spar
    refine: 2
joints:
  - {name: spar_z, type: prismatic, parent: world, child: spar, axis: [0, 0, 1]}
  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}   # the PTO's joint
