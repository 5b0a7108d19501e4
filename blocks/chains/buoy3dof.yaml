# A 3-DoF taut-moored power buoy: the paper's 2-DoF chain (pitch, then heave along the
# tether) with a second tether angle, roll, out of the wave plane. The buoy is a
# spherical pendulum on a spring tether anchored at the base origin.
#   joint 1, pitch (revolute about z0, horizontal): as the paper's theta1
#   joint 2, roll (revolute about z1 = [cos theta, sin theta, 0], perpendicular to the
#            pitch axis and to the tether)
#   joint 3, heave (prismatic along the tether z2 = [cos phi sin theta, -cos phi cos theta, -sin phi])
# At phi = 0 the tether is the paper's z1 = [sin theta, -cos theta, 0]; phi = 0 with
# phi' = 0 is invariant when roll is not driven, so this chain reproduces Buoy2DoF there.
name: Buoy3DoF
description: >-
  Taut-moored power buoy in heave, pitch and roll (3-DoF kinematic chain: the paper's pitch-heave
  chain with a second tether angle out of the wave plane); heave travel limited to |z| <= z_max.
gravity: [0, 9.81, 0]         # m/s2 in the base frame: at theta = phi = 0 the tether points along -y0 (up)
parameters:
  m:       {start: 250.0, unit: kg, min: 0, exclusive_min: true, description: Buoy mass}
  k:       {start: 10000.0, unit: N/m, min: 0, description: Stiffness of the energy-accumulation spring}
  I:       {start: 395.8333333333333, unit: kg.m2, min: 0, exclusive_min: true, description: "Pitch inertia, solid cylinder about a diameter m (3 r^2 + h^2) / 12"}
  I_roll:  {start: 395.8333333333333, unit: kg.m2, min: 0, exclusive_min: true, description: "Roll inertia (the cylinder is symmetric, so equal to I)"}
  c:       {start: 0.0, unit: N.s/m, min: 0, description: Optional linear heave damping}
  k_theta: {start: 0.0, unit: N.m/rad, min: 0, description: Optional pitch restoring stiffness}
  c_theta: {start: 0.0, unit: N.m.s/rad, min: 0, description: Optional pitch damping}
  k_phi:   {start: 0.0, unit: N.m/rad, min: 0, description: Optional roll restoring stiffness}
  c_phi:   {start: 0.0, unit: N.m.s/rad, min: 0, description: Optional roll damping}
  z_max:   {start: 2.0, unit: m, min: 0, exclusive_min: true, description: "Heave travel limit, |z| <= z_max"}
joints:
  - name: theta
    description: Pitch angle of the tether in the wave plane
    type: revolute
    dh: {theta: q + 90 deg, d: 0, a: 0, alpha: 90 deg}
    rate: omega
    acceleration: alpha
    start: {position: theta0, rate: omega0}
    stiffness: k_theta
    damping: c_theta
  - name: phi
    description: Roll angle of the tether out of the wave plane
    type: revolute
    dh: {theta: q - 90 deg, d: 0, a: 0, alpha: 90 deg}
    rate: omega_phi
    acceleration: alpha_phi
    start: {position: phi0, rate: omega_phi0}
    stiffness: k_phi
    damping: c_phi
  - name: z
    description: Heave displacement along the tether
    type: prismatic
    dh: {theta: 0, d: q, a: 0, alpha: 0}
    rate: v
    acceleration: a
    start: {position: z0, rate: v0}
    stiffness: k
    damping: c
    limit: z_max
bodies:
  - name: pitch_inertia       # y1 = z0: the pitch axis
    link: theta
    mass: 0
    inertia: [[0, 0, 0], [0, I, 0], [0, 0, 0]]
  - name: roll_inertia        # y2 = z1: the roll axis
    link: phi
    mass: 0
    inertia: [[0, 0, 0], [0, I_roll, 0], [0, 0, 0]]
  - name: buoy
    link: z
    mass: m
    buoyancy: m
    centre: [0, 0, 0]
    inertia: 0
inputs:
  F_wave:   {joint: z, gain: 1, unit: N, description: Wave excitation force along the tether}
  tau_wave: {joint: theta, gain: 1, unit: N.m, description: Wave excitation torque about the pitch axis}
  tau_roll: {joint: phi, gain: 1, unit: N.m, description: Excitation torque about the roll axis (0 for waves in the pitch plane)}
  F_pto:    {joint: z, gain: -1, unit: N, description: Generator reaction force (opposes positive heave)}
