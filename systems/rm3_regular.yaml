# WEC-Sim's regression case RegularWaves/regular on our own Capytaine solve of RM3 (blocks/devices/rm3.yaml):
# regular wave H = 2.5 m, T = 8 s with a 100 s ramp, a linear PTO of 1.2e6 N.s/m on the float-spar stroke, no
# body-to-body interaction (WEC-Sim's default), dt 0.1 s, 200 s. Units: SI.
name: rm3_regular
description: RM3 (our Capytaine solve) in WEC-Sim's regular-wave regression case, H = 2.5 m, T = 8 s, PTO 1.2e6 N.s/m
components:
  wave:
    fmu: ../fmus/Rm3RegularWave.fmu
    start: {H: 2.5, T: 8.0, t_ramp: 100.0}     # m, s, s
  device:
    fmu: ../fmus/Rm3Device.fmu
    start: {b2b: false}
  pto:
    fmu: ../fmus/LinearPTO.fmu
    start: {c: 1.2e6, k: 0.0}                  # N.s/m, N/m
connections:
  - {from: wave.F_exc_float_heave, to: device.F_exc_float_heave}   # N
  - {from: wave.F_exc_spar_heave, to: device.F_exc_spar_heave}     # N
  - {from: device.stroke, to: pto.x}                               # m
  - {from: device.stroke_rate, to: pto.v}                          # m/s
  - {from: pto.F_pto, to: device.F_pto_stroke}                     # N
experiment:
  stop_time: 200.0      # s
  step_size: 0.1        # s: WEC-Sim's
record:
  interval: 0.1         # s
  signals: [wave.eta, device.float_heave, device.spar_heave, device.stroke, device.stroke_rate, pto.F_pto, pto.P,
            pto.E, device.E_mech, device.E_rad]
report:
  power: pto.P
  energy: pto.E
  window: [120.0, 200.0] # s: the last 80 s, after the ramp
  displacement: device.stroke
