# RM3 on WEC-Sim's WAMIT data (wecsim/rm3.out, Apache-2.0, WEC-Sim): the device of WEC-Sim's regression
# case, for the comparison with its results. Units: SI.
name: rm3_wamit
description: DOE Reference Model 3 on WEC-Sim's own WAMIT data (rm3.out, both bodies together); joints spar_z (spar heave) and stroke (float relative to spar)
water: {rho: 1000.0, g: 9.81, depth: infinite}
bem:
  file: wecsim/rm3.out                   # WAMIT 7.2 output, 0.02-5.2 rad/s, irregular frequencies removed
bodies:
  - name: float
    mesh: wecsim/rm3_float.stl
    mesh_offset: [0.0, 0.0, -0.72]      # m: the STL is about the centre of gravity
    center_of_mass: [0.0, 0.0, -0.72]
    mass: equilibrium                    # about 727 t
    inertia: [20907301.0, 21306090.66, 37085481.11]   # kg.m2 about the centre of mass
    bem_name: body1      # WAMIT numbers its bodies
  - name: spar
    mesh: wecsim/rm3_plate.stl
    mesh_offset: [0.0, 0.0, -21.29]
    center_of_mass: [0.0, 0.0, -21.29]
    mass: equilibrium                    # about 878 t
    inertia: [94419614.57, 94407091.24, 28542224.82]
    bem_name: body2
joints:
  - {name: spar_z, type: prismatic, parent: world, child: spar, axis: [0, 0, 1]}
  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}   # the PTO's joint
