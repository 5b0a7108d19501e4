# The paper's cylinder with BEM hydrodynamics (blocks/bodies/paper_cylinder.yaml) on a linear PTO (issue 17's
# control studies: tune pto.c, pto.k with `orchestrator optimize`), in a regular wave. Units: SI.
name: cylinder_pto_regular
description: The paper's cylinder with BEM hydrodynamics on a LinearPTO in a regular wave H = 1 m, T = 3.5 s
components:
  wave:
    fmu: ../fmus/PaperCylinderRegularWave.fmu
    start: {H: 1.0, T: 3.5, t_ramp: 5.0}       # m, s, s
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
  stop_time: 60.0       # s
  step_size: 0.01       # s
record:
  interval: 0.05        # s
  signals: [wave.eta, wave.F_exc, buoy.z, buoy.v, pto.F_pto, pto.P, pto.P_elec, pto.E, buoy.E_mech, buoy.E_rad]
report:
  power: pto.P
  energy: pto.E
  window: [20.0, 60.0]  # s, after the start-up
  displacement: buoy.z
  contacts: buoy.stop_hits
