# The paper's 1-DoF power buoy (its Fig. 6): wave force -> buoy (heave) -> linear generator.
# One-way coupling as in the paper: the generator's reaction force is not fed back.
# Units: SI (times in s, lengths in m, forces in N, power in W).
name: paper_1dof
description: 1-DoF buoy in a regular wave H = 1.75 m, T = 3.5 s, with the linear generator (one-way)
components:
  wave:
    fmu: ../fmus/SineWave.fmu
    start: {H: 1.75, T: 3.5}            # m, s
  buoy:
    fmu: ../fmus/Buoy1DoF.fmu
    start: {m: 250.0, k: 10000.0, z_max: 2.0}   # kg, N/m, m
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317}              # ohm, the paper's load for T = 3.5 s
connections:
  - {from: wave.F, to: buoy.F_wave}     # N
  - {from: buoy.z, to: generator.z}     # m
  - {from: buoy.v, to: generator.v}     # m/s
experiment:
  start_time: 0.0       # s
  stop_time: 60.0       # s
  step_size: 0.001      # s, communication step
  algorithm: gauss-seidel
  input_approximation: midpoint
record:
  interval: 0.01        # s
  signals: [wave.F, buoy.z, buoy.v, buoy.a, buoy.E_mech, buoy.stop_hits, generator.emf, generator.i,
            generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [10.0, 60.0]  # s, mean power averaged over this window
  displacement: buoy.z
  contacts: buoy.stop_hits
