# The paper's 2-DoF power buoy (Tables 2-3): a revolute joint (pitch) then a prismatic
# joint (heave) along the rotated axis z1 = [sin theta, -cos theta, 0].
# The buoy swings about the pivot at the base origin; its mass centre is the origin of
# frame 2 (d_c2 = d2, Table 3). The pitch inertia I rides on link 1 about z0 (= y1 of
# frame 1), as in the paper; the parallel-axis part m*z^2 comes out of the derivation.
name: Buoy2DoF
description: >-
  Power buoy in heave and pitch (2-DoF kinematic chain, Tables 2-3 of the paper):
  m z'' - m z omega^2 + k z = F_wave - F_pto and (I + m z^2) omega' + 2 m z v omega = tau_wave,
  heave travel limited to |z| <= z_max by an inelastic hard stop.
gravity: [0, 9.81, 0]         # m/s2 in the base frame: at theta = 0 the heave axis z1 points along -y0 (up)
parameters:
  m:       {start: 250.0, unit: kg, min: 0, exclusive_min: true, description: Buoy mass}
  k:       {start: 10000.0, unit: N/m, min: 0, description: Stiffness of the energy-accumulation spring}
  I:       {start: 395.8333333333333, unit: kg.m2, min: 0, exclusive_min: true, description: "Pitch inertia, solid cylinder about a diameter m (3 r^2 + h^2) / 12"}
  c:       {start: 0.0, unit: N.s/m, min: 0, description: Optional linear heave damping (0 in the paper)}
  k_theta: {start: 0.0, unit: N.m/rad, min: 0, description: Optional pitch restoring stiffness (0 in the paper)}
  c_theta: {start: 0.0, unit: N.m.s/rad, min: 0, description: Optional pitch damping (0 in the paper)}
  z_max:   {start: 2.0, unit: m, min: 0, exclusive_min: true, description: "Heave travel limit, |z| <= z_max"}
joints:
  - name: theta
    description: Pitch angle
    type: revolute
    dh: {theta: q, d: 0, a: 0, alpha: 90 deg}
    rate: omega
    acceleration: alpha
    start: {position: theta0, rate: omega0}
    stiffness: k_theta
    damping: c_theta
  - name: z
    description: Heave displacement along the rotated axis (d2)
    type: prismatic
    dh: {theta: 0, d: q, a: 0, alpha: 0}
    rate: v
    acceleration: a
    start: {position: z0, rate: v0}
    stiffness: k
    damping: c
    limit: z_max
bodies:
  - name: pitch_inertia       # link 1 carries the buoy's pitch inertia (no mass), Table 2
    link: theta
    mass: 0
    centre: [0, 0, 0]
    inertia: [[0, 0, 0], [0, I, 0], [0, 0, 0]]
  - name: buoy                # link 2 carries the buoy's mass at its centre, Table 3
    link: z
    mass: m
    buoyancy: m
    centre: [0, 0, 0]
    inertia: 0
inputs:
  F_wave:   {joint: z, gain: 1, unit: N, description: Wave excitation force along the heave axis}
  tau_wave: {joint: theta, gain: 1, unit: N.m, description: Wave excitation torque about the pitch axis}
  F_pto:    {joint: z, gain: -1, unit: N, description: Generator reaction force (opposes positive heave)}
