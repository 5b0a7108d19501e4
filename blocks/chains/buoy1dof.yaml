# The paper's 1-DoF power buoy (Table 1): one prismatic joint, heave.
# DH rows are (theta, d, a, alpha); q marks the joint variable. Angles take 'deg'.
# Lengths m, angles rad, masses kg, inertias kg.m2 about the mass centre in the link frame.
name: Buoy1DoF
description: >-
  Power buoy in heave (1-DoF kinematic chain, Table 1 of the paper): m z'' + c z' + k z = F_wave - F_pto,
  travel limited to |z| <= z_max by an inelastic hard stop.
gravity: [0, 0, -9.81]        # m/s2 in the base frame (z0 points up)
parameters:
  m:     {start: 250.0, unit: kg, min: 0, exclusive_min: true, description: Buoy mass (with the generator's moving mass)}
  k:     {start: 10000.0, unit: N/m, min: 0, description: Stiffness of the energy-accumulation spring}
  c:     {start: 0.0, unit: N.s/m, min: 0, description: Optional linear heave damping (0 in the paper)}
  z_max: {start: 2.0, unit: m, min: 0, exclusive_min: true, description: "Travel limit (spring maximum length), |z| <= z_max"}
joints:
  - name: z
    description: Heave displacement from static equilibrium
    type: prismatic
    dh: {theta: 0, d: q, a: 0, alpha: 0}
    rate: v
    acceleration: a
    start: {position: z0, rate: v0}
    stiffness: k
    damping: c
    limit: z_max
bodies:
  - name: buoy
    link: z
    mass: m
    buoyancy: m               # static buoyancy equals gravity (paper): they cancel in V
    centre: [0, 0, 0]
    inertia: 0
inputs:
  F_wave: {joint: z, gain: 1, unit: N, description: Wave excitation force on the buoy (upward positive)}
  F_pto:  {joint: z, gain: -1, unit: N, description: Generator reaction force (opposes positive heave)}
