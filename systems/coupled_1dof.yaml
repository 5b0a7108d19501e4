# The 1-DoF buoy with the generator's reaction force fed back (two-way coupling).
# The energy books balance: work of the wave = change of mechanical energy + change of the
# coil's magnetic energy + energy dissipated in the coil and delivered to the load. Units: SI.
name: coupled_1dof
description: 1-DoF buoy and linear generator with the reaction force F_pto fed back to the buoy
components:
  wave:
    fmu: ../fmus/SineWave.fmu
    start: {H: 1.75, T: 3.5}            # m, s
  buoy:
    fmu: ../fmus/Buoy1DoF.fmu
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317}              # ohm
connections:
  - {from: wave.F, to: buoy.F_wave}         # N
  - {from: buoy.z, to: generator.z}         # m
  - {from: buoy.v, to: generator.v}         # m/s
  - {from: generator.F_pto, to: buoy.F_pto} # N, the feedback the paper leaves out
experiment:
  start_time: 0.0       # s
  stop_time: 60.0       # s
  step_size: 0.001      # s
  algorithm: gauss-seidel
  input_approximation: midpoint
record:
  interval: 0.01        # s
  signals: [wave.F, buoy.z, buoy.v, buoy.E_mech, buoy.W_F_wave, buoy.W_F_pto, buoy.stop_hits,
            generator.i, generator.P, generator.F_pto, generator.E, generator.E_coil, generator.E_mag]
report:
  power: generator.P
  energy: generator.E
  window: [10.0, 60.0]  # s
  displacement: buoy.z
  contacts: buoy.stop_hits
