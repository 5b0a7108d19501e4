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
# the BEM grid to 9 rad/s, where the damping has fallen to 4 % of its peak: above, the lid leaves an irregular
# frequency at 9.6 rad/s that would make the radiation fit non-passive; waves to 8.5 rad/s
frequencies: {min: 0.3, max: 9.0, count: 30}
waves: {max: 8.5}
mesh: {lid: -0.02}    # m: WecOptTool's tutorial lid, 2 cm down
