# The paper's cylinder with BEM hydrodynamics in a measured sea: the spectrum an NDBC buoy recorded on
# 13 January 2018 at 11:40 UTC (data/ndbc_spectral_density_2018-01.txt, MHKiT's example
# data), two-way with the paper's linear generator. Units: SI.
name: hydro_measured
description: The paper's cylinder with BEM hydrodynamics in a measured NDBC spectrum (2018-01-13 11:40), two-way
components:
  wave:
    fmu: ../fmus/PaperCylinderIrregularWave.fmu
    start:
      spectrum: measured
      spectrum_file: ../data/ndbc_spectral_density_2018-01.txt   # relative to this file
      spectrum_time: "2018-01-13 11:40"
      seed: 1
      n_components: 200
      t_ramp: 20.0      # s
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
  stop_time: 1200.0     # s
  step_size: 0.01       # s
record:
  interval: 0.1         # s
  signals: [wave.eta, wave.F_exc, wave.Hm0, wave.Te, buoy.z, buoy.v, buoy.stop_hits, generator.P, generator.E]
report:
  power: generator.P
  energy: generator.E
  window: [60.0, 1200.0] # s
  displacement: buoy.z
  contacts: buoy.stop_hits
