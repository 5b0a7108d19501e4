# The 3-DoF taut-moored buoy (heave, pitch, roll; blocks/chains/buoy3dof.yaml) in a regular
# wave, with the generator fed back, and a small roll excitation: not in the paper. Units: SI.
name: buoy3dof
description: 3-DoF buoy (pitch, roll, heave) with the wave and the generator (two-way)
components:
  wave:
    fmu: ../fmus/SineWave.fmu
    start: {H: 1.75, T: 3.5, lever: 0.5}    # m, s, m
  roll_wave:
    fmu: ../fmus/SineWave.fmu
    start: {H: 0.25, T: 3.5, lever: 0.5, phase: 1.5707963267948966}   # a weaker cross wave, 90 deg behind
  buoy:
    fmu: ../fmus/Buoy3DoF.fmu
    start: {k_theta: 20000.0, k_phi: 20000.0}  # N.m/rad: a mooring that rights the tether
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317}                   # ohm
connections:
  - {from: wave.F, to: buoy.F_wave}          # N
  - {from: wave.tau, to: buoy.tau_wave}      # N.m
  - {from: roll_wave.tau, to: buoy.tau_roll} # N.m
  - {from: buoy.z, to: generator.z}          # m
  - {from: buoy.v, to: generator.v}          # m/s
  - {from: generator.F_pto, to: buoy.F_pto}  # N
experiment:
  start_time: 0.0       # s
  stop_time: 30.0       # s
  step_size: 0.001      # s
  algorithm: gauss-seidel
record:
  interval: 0.01        # s
  signals: [wave.F, buoy.z, buoy.theta, buoy.phi, buoy.E_mech, buoy.stop_hits, generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [10.0, 30.0]  # s
  displacement: buoy.z
  contacts: buoy.stop_hits
