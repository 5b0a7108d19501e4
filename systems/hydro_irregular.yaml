# The paper's cylinder with BEM hydrodynamics in an irregular sea (JONSWAP, Hs = 2 m, Tp = 8 s,
# gamma = 3.3, 200 components), two-way with the paper's linear generator. Units: SI.
name: hydro_irregular
description: The paper's cylinder with BEM hydrodynamics in a JONSWAP sea Hs = 2 m, Tp = 8 s, two-way with the generator
components:
  wave:
    fmu: ../fmus/PaperCylinderIrregularWave.fmu
    start: {spectrum: jonswap, Hs: 2.0, Tp: 8.0, gamma: 3.3, seed: 1, n_components: 200, t_ramp: 20.0}  # m, s, -, s
  buoy:
    fmu: ../fmus/PaperCylinderBuoy.fmu
  generator:
    fmu: ../fmus/LinearGenerator.fmu
    start: {R_load: 1.317, z_max: 2.0}         # ohm, m
connections:
  - {from: wave.F_exc, to: buoy.F_exc}         # N
  - {from: buoy.z, to: generator.z}            # m
  - {from: buoy.v, to: generator.v}            # m/s
  - {from: generator.F_pto, to: buoy.F_pto}    # N
experiment:
  stop_time: 1200.0     # s: 20 minutes of sea
  step_size: 0.01       # s: 800 steps per peak period, 25 per period of the shortest components (2.5 s)
record:
  interval: 0.1         # s
  signals: [wave.eta, wave.F_exc, buoy.z, buoy.v, buoy.stop_hits, generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [60.0, 1200.0] # s, after the start-up
  displacement: buoy.z
  contacts: buoy.stop_hits
