# The paper's cylinder with BEM hydrodynamics on a linear PTO in an irregular sea (JONSWAP Hs = 1.5 m, Tp = 6 s,
# 200 components, seeded): for `orchestrator optimize --sea` and `power-matrix`. Units: SI.
name: cylinder_pto_irregular
description: The paper's cylinder with BEM hydrodynamics on a LinearPTO in a JONSWAP sea Hs = 1.5 m, Tp = 6 s
components:
  wave:
    fmu: ../fmus/PaperCylinderIrregularWave.fmu
    start: {Hs: 1.5, Tp: 6.0, gamma: 3.3, seed: 1, t_ramp: 20.0}   # m, s, 1, -, s
  buoy:
    fmu: ../fmus/PaperCylinderBuoy.fmu
  pto:
    fmu: ../fmus/LinearPTO.fmu
    start: {c: 20000.0, k: 0.0}                # N.s/m, N/m
connections:
  - {from: wave.F_exc, to: buoy.F_exc}         # N
  - {from: buoy.z, to: pto.x}                  # m
  - {from: buoy.v, to: pto.v}                  # m/s
  - {from: pto.F_pto, to: buoy.F_pto}          # N
experiment:
  stop_time: 1200.0     # s: 20 minutes of sea
  step_size: 0.01       # s
record:
  interval: 0.1         # s
  signals: [wave.eta, buoy.z, buoy.v, pto.F_pto, pto.P, pto.P_elec, pto.E]
report:
  power: pto.P
  energy: pto.E
  window: [60.0, 1200.0] # s, after the start-up
  displacement: buoy.z
  contacts: buoy.stop_hits
