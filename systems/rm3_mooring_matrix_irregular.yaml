# WEC-Sim's Mooring/MooringMatrix example (WEC-Sim_Applications, Apache-2.0) in a JONSWAP sea Hs = 2.5 m, Tp = 8 s
# (200 components, seeded) in place of its imported one, for the studies (power matrices): RM3 free in surge, heave
# and pitch (blocks/devices/rm3_moored.yaml, WEC-Sim's WAMIT data, no body-to-body interaction), WEC-Sim's PTO of
# 1.2e6 N.s/m on the stroke, and its mooring matrix at the origin: a surge stiffness of 1e5 N/m, no damping, no
# pretension. dt 0.1 s, a 40 s ramp. Units: SI.
name: rm3_mooring_matrix_irregular
description: RM3 moored by WEC-Sim's mooring matrix (surge 1e5 N/m) in a JONSWAP sea Hs = 2.5 m, Tp = 8 s, PTO 1.2e6 N.s/m
components:
  wave:
    fmu: ../fmus/Rm3MooredIrregularWave.fmu
    start: {Hs: 2.5, Tp: 8.0, gamma: 3.3, seed: 1, t_ramp: 40.0}   # m, s, 1, -, s
  device:
    fmu: ../fmus/Rm3MooredDevice.fmu
  pto:
    fmu: ../fmus/LinearPTO.fmu
    start: {c: 1.2e6, k: 0.0}                  # N.s/m, N/m
  mooring:
    fmu: ../fmus/MooringMatrix.fmu
    start: {k_11: 1.0e5}                       # N/m: surge; every other entry 0
connections:
  - {from: wave.F_exc_float_surge, to: device.F_exc_float_surge}   # N
  - {from: wave.F_exc_float_heave, to: device.F_exc_float_heave}   # N
  - {from: wave.F_exc_float_pitch, to: device.F_exc_float_pitch}   # N.m
  - {from: wave.F_exc_spar_surge, to: device.F_exc_spar_surge}     # N
  - {from: wave.F_exc_spar_heave, to: device.F_exc_spar_heave}     # N
  - {from: wave.F_exc_spar_pitch, to: device.F_exc_spar_pitch}     # N.m
  - {from: device.stroke, to: pto.x}                               # m
  - {from: device.stroke_rate, to: pto.v}                          # m/s
  - {from: pto.F_pto, to: device.F_pto_stroke}                     # N
  - {from: device.floating_surge, to: mooring.surge}               # m: the spar at the mooring's point, the origin
  - {from: device.floating_heave, to: mooring.heave}               # m
  - {from: device.floating_pitch, to: mooring.pitch}               # rad
  - {from: device.floating_surge_rate, to: mooring.surge_rate}     # m/s
  - {from: device.floating_heave_rate, to: mooring.heave_rate}     # m/s
  - {from: device.floating_pitch_rate, to: mooring.pitch_rate}     # rad/s
  - {from: mooring.F_surge, to: device.F_floating_surge}           # N
  - {from: mooring.F_heave, to: device.F_floating_heave}           # N
  - {from: mooring.M_pitch, to: device.F_floating_pitch}           # N.m
experiment:
  stop_time: 400.0      # s: WEC-Sim's
  step_size: 0.1        # s
record:
  interval: 0.1         # s
  signals: [wave.eta, device.floating_surge, device.floating_heave, device.floating_pitch, device.float_surge, device.float_heave, device.float_pitch, device.spar_surge,
            device.spar_heave, device.spar_pitch, device.stroke, pto.F_pto, pto.P, pto.E, mooring.F_surge,
            mooring.E_stored]
report:
  power: pto.P
  energy: pto.E
  window: [200.0, 400.0] # s, after the start-up
  displacement: device.stroke
