# The paper's cylinder with BEM hydrodynamics (blocks/bodies/paper_cylinder.yaml, Capytaine) in a
# regular wave, two-way with the paper's linear generator. Units: SI.
name: hydro_regular
description: The paper's cylinder with BEM hydrodynamics in a regular wave H = 1.75 m, T = 3.5 s, two-way with the generator
components:
  wave:
    fmu: ../fmus/PaperCylinderRegularWave.fmu
    start: {H: 1.75, T: 3.5, t_ramp: 10.0}     # m, s, s
  buoy:
    fmu: ../fmus/PaperCylinderBuoy.fmu
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317, z_max: 2.0}         # ohm, m (the buoy's travel)
connections:
  - {from: wave.F_exc, to: buoy.F_exc}         # N
  - {from: buoy.z, to: generator.z}            # m
  - {from: buoy.v, to: generator.v}            # m/s
  - {from: generator.F_pto, to: buoy.F_pto}    # N
experiment:
  stop_time: 120.0      # s
  step_size: 0.01       # s: 350 steps per wave period
record:
  interval: 0.05        # s
  signals: [wave.eta, wave.F_exc, buoy.z, buoy.v, buoy.F_rad, buoy.E_mech, buoy.E_rad, buoy.stop_hits,
            generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [60.0, 120.0] # s, after the start-up
  displacement: buoy.z
  contacts: buoy.stop_hits
