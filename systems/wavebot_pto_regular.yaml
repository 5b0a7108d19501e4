# Sandia's WaveBot (blocks/bodies/wavebot.yaml) on a LinearPTO with a 750 N force limit in WecOptTool's first
# tutorial's wave (0.3 Hz, amplitude 0.0625 m): our causal controllers against WecOptTool's optimal control
# (tests/test_wecopttool.py). Units: SI.
name: wavebot_pto_regular
description: WaveBot on a force-limited LinearPTO (750 N) in a regular wave H = 0.125 m, T = 3.333 s
components:
  wave:
    fmu: ../fmus/WavebotRegularWave.fmu
    start: {H: 0.125, T: 3.3333333333333335, t_ramp: 10.0}   # m, s, s
  buoy:
    fmu: ../fmus/WavebotBuoy.fmu
  pto:
    fmu: ../fmus/LinearPTO.fmu
    start: {c: 1000.0, k: 0.0, F_max: 750.0}   # N.s/m, N/m, N
connections:
  - {from: wave.F_exc, to: buoy.F_exc}         # N
  - {from: buoy.z, to: pto.x}                  # m
  - {from: buoy.v, to: pto.v}                  # m/s
  - {from: pto.F_pto, to: buoy.F_pto}          # N
experiment:
  stop_time: 60.0       # s
  step_size: 0.01       # s
record:
  interval: 0.05        # s
  signals: [wave.eta, wave.F_exc, buoy.z, buoy.v, pto.F_pto, pto.P, pto.E]
report:
  power: pto.P
  energy: pto.E
  window: [33.3333333333333, 60.0]  # s: the last 8 wave periods
  displacement: buoy.z
  contacts: buoy.stop_hits
