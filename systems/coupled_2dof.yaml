# The paper's 2-DoF power buoy (pitch and heave) with the generator's reaction force fed back to it
# (two-way coupling; the paper leaves the reaction out). Units: SI.
name: coupled_2dof
description: 2-DoF buoy and linear generator with the reaction force F_pto fed back to the buoy
components:
  wave:
    fmu: ../fmus/SineWave.fmu
    start: {H: 1.75, T: 3.5, lever: 0.5}   # m, s, m
  buoy:
    fmu: ../fmus/Buoy2DoF.fmu
    start: {m: 250.0, k: 10000.0, I: 395.8333333333333, z_max: 2.0}   # kg, N/m, kg.m2, m
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317, z_max: 2.0}     # ohm, m (the buoy's travel)
connections:
  - {from: wave.F, to: buoy.F_wave}        # N
  - {from: wave.tau, to: buoy.tau_wave}    # N.m
  - {from: buoy.z, to: generator.z}        # m
  - {from: buoy.v, to: generator.v}        # m/s
  - {from: generator.F_pto, to: buoy.F_pto} # N, the feedback the paper leaves out
experiment:
  start_time: 0.0       # s
  stop_time: 60.0       # s
  step_size: 0.001      # s
  algorithm: gauss-seidel
  input_approximation: midpoint
record:
  interval: 0.01        # s
  signals: [wave.F, wave.tau, buoy.z, buoy.v, buoy.theta, buoy.omega, buoy.E_mech, buoy.stop_hits,
            generator.emf, generator.i, generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [10.0, 60.0]  # s
  displacement: buoy.z
  contacts: buoy.stop_hits
