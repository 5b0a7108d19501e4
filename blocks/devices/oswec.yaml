# WEC-Sim's oscillating surge WEC (OSWEC): a flap hinged to a base on the seabed, a rotary PTO on the hinge.
# WEC-Sim's geometry (wecsim/README.md: Apache-2.0, WEC-Sim), our own Capytaine solve of flap and base
# together (finite depth). The flap is buoyant and held by the hinge: its DOFs are taken about the hinge
# (reference_point), where its hydrostatics and gravity give the restoring moment. Units: SI.
name: oswec
description: WEC-Sim's OSWEC, a flap hinged at z = -8.9 m on a fixed base in 10.9 m of water, our Capytaine solve; joint hinge (flap pitch)
water: {rho: 1000.0, g: 9.81, depth: 10.9}
bem:
  solve: capytaine
  # 0.2-6 rad/s: the radiation memory needs the band where the flap's damping falls (at 3 rad/s it is still a
  # quarter of its peak); the 1 m panels are coarse above 3.4 rad/s (5 panels per wavelength), so the wave
  # FMUs take waves up to 3 rad/s only (periods from 2.1 s)
  frequencies: {min: 0.2, max: 6.0, count: 59}
waves: {max: 3.0}
bodies:
  - name: flap
    mesh: wecsim/oswec_flap.stl
    mesh_offset: [0.0, 0.0, -3.9]        # m: the STL is about the centre of gravity
    center_of_mass: [0.0, 0.0, -3.9]
    mass: 127000.0                       # kg
    inertia: [1850000.0, 1850000.0, 1850000.0]   # kg.m2 about the centre of mass
    reference_point: [0.0, 0.0, -8.9]    # the hinge
  - name: base
    mesh: wecsim/oswec_base.stl
    mesh_offset: [0.0, 0.0, -10.9]
    fixed: true
joints:
  - {name: hinge, type: revolute, parent: world, child: flap, axis: [0, 1, 0], origin: [0, 0, -8.9]}
