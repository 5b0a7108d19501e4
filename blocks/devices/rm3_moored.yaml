# RM3 as WEC-Sim's mooring examples run it (WEC-Sim_Applications, Mooring/, Apache-2.0; wecsim/README.md): the spar
# on a Floating (3DOF) joint from the world at the origin (surge, heave and pitch in the x-z plane), the float
# sliding along the spar's axis through the PTO's joint, on WEC-Sim's WAMIT data (all six DOFs of both bodies).
# Nothing holds it in surge but a mooring block on the spar (systems/rm3_mooring_matrix*.yaml). Units: SI.
name: rm3_moored
description: DOE Reference Model 3 free in surge, heave and pitch (WEC-Sim's Floating 3DOF joint) on WEC-Sim's WAMIT data, for a mooring; joints floating (spar surge, heave, pitch at the origin) and stroke (float relative to spar)
water: {rho: 1000.0, g: 9.81, depth: infinite}
bem:
  file: wecsim/rm3.out                   # WAMIT 7.2 output, 0.02-5.2 rad/s, irregular frequencies removed
fit: {max: 1.25}
waves: {max: 1.25}
b2b: false             # WEC-Sim's default: the interaction's fit (surge and pitch of both bodies) is refused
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
  - {name: floating, type: planar, parent: world, child: spar, origin: [0, 0, 0]}   # m: WEC-Sim's constraint location
  - {name: stroke, type: prismatic, parent: spar, child: float, axis: [0, 0, 1]}    # the PTO's joint
