# RM3 (WEC-Sim's WAMIT data, blocks/devices/rm3_wamit.yaml: its band reaches 5.1 rad/s, where our own solve's is
# good to 1.25 rad/s) in an irregular sea: a JONSWAP spectrum Hs = 2.5 m, Tp = 8 s (200 components, seeded), a
# linear PTO of 1.2e6 N.s/m on the float-spar stroke, body-to-body interaction on, dt 0.1 s. Units: SI.
name: rm3_irregular
description: RM3 (WEC-Sim's WAMIT data) in a JONSWAP sea Hs = 2.5 m, Tp = 8 s, linear PTO 1.2e6 N.s/m
components:
  wave:
    fmu: ../fmus/Rm3WamitIrregularWave.fmu
    start: {Hs: 2.5, Tp: 8.0, gamma: 3.3, seed: 1, t_ramp: 50.0}   # m, s, 1, -, s
  device:
    fmu: ../fmus/Rm3WamitDevice.fmu
  pto:
    fmu: ../fmus/LinearPTO.fmu
    start: {c: 1.2e6, k: 0.0}                # N.s/m, N/m
connections:
  - {from: wave.F_exc_float_heave, to: device.F_exc_float_heave}   # N
  - {from: wave.F_exc_spar_heave, to: device.F_exc_spar_heave}     # N
  - {from: device.stroke, to: pto.x}                               # m
  - {from: device.stroke_rate, to: pto.v}                          # m/s
  - {from: pto.F_pto, to: device.F_pto_stroke}                     # N
experiment:
  stop_time: 1200.0     # s: 20 minutes of sea
  step_size: 0.1        # s
record:
  interval: 0.1         # s
  signals: [wave.eta, device.float_heave, device.spar_heave, device.stroke, pto.F_pto, pto.P, pto.E]
report:
  power: pto.P
  energy: pto.E
  window: [100.0, 1200.0] # s, after the start-up
  displacement: device.stroke
