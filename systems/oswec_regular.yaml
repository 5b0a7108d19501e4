# WEC-Sim's OSWEC (blocks/devices/oswec.yaml: a flap hinged on a fixed base, our Capytaine solve) in a regular
# wave H = 2.5 m, T = 8 s with a 100 s ramp, a rotary PTO of 12 000 N.m.s/rad on the hinge (WEC-Sim's example),
# dt 0.1 s, 400 s. Units: SI.
name: oswec_regular
description: WEC-Sim's OSWEC (our Capytaine solve) in a regular wave H = 2.5 m, T = 8 s, rotary PTO 12 000 N.m.s/rad
components:
  wave:
    fmu: ../fmus/OswecRegularWave.fmu
    start: {H: 2.5, T: 8.0, t_ramp: 100.0}     # m, s, s
  device:
    fmu: ../fmus/OswecDevice.fmu
  pto:
    fmu: ../fmus/RotaryPTO.fmu
    start: {c: 12000.0, k: 0.0}                # N.m.s/rad, N.m/rad
connections:
  - {from: wave.F_exc_flap_pitch, to: device.F_exc_flap_pitch}   # N.m
  - {from: device.hinge, to: pto.x}                              # rad
  - {from: device.hinge_rate, to: pto.v}                         # rad/s
  - {from: pto.F_pto, to: device.F_pto_hinge}                    # N.m
experiment:
  stop_time: 400.0      # s
  step_size: 0.1        # s
record:
  interval: 0.1         # s
  signals: [wave.eta, device.flap_pitch, device.hinge_rate, pto.F_pto, pto.P, pto.E, device.E_mech, device.E_rad]
report:
  power: pto.P
  energy: pto.E
  window: [200.0, 400.0] # s, after the ramp
  displacement: device.flap_pitch
