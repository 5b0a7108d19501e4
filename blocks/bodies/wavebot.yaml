# Sandia's WaveBot in heave, the hull of WecOptTool's first tutorial (wecopttool.geom.WaveBot: a cylinder of
# r1 = 0.88 m over a conic frustum to r2 = 0.35 m, draft 0.53 m), meshed by tools/wavebot_mesh.py: 1 008 panels
# below the waterline. Here for the comparison with WecOptTool's optimal control (tests/test_wecopttool.py).
# Lengths m, masses kg, angular frequencies rad/s.
name: wavebot
description: Sandia's WaveBot (WecOptTool's tutorial hull), r 0.88 m, draft 0.53 m, in heave
geometry: {type: mesh, file: wavebot.gdf}
water_depth: infinite
rho: 1025.0           # kg/m3, WecOptTool's default
g: 9.81               # m/s2
dofs: [heave]
mass: equilibrium     # kg: rho times the displaced volume (875 kg), as WecOptTool takes it
travel: 1.0           # m
# the BEM grid to 16 rad/s (wavelength 0.24 m: 4 panels of 0.06 m); waves to 9 rad/s (an irregular frequency the lid leaves at 9.6 rad/s)
frequencies: {min: 0.3, max: 16.0, count: 50}
waves: {max: 9.0}
mesh: {lid: -0.02}    # m: WecOptTool's tutorial lid, 2 cm down
