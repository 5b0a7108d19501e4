# The paper's cylinder (r = 2.5 m, h = 0.5 m) as a floating body, ballasted to float at half its
# height: draft 0.25 m, mass from equilibrium (rho V = 5 058 kg; the paper's 250 kg would float it at
# 1.2 cm, too thin for a BEM mesh to resolve). Heave only: the hydro systems drive the generator.
# Lengths m, masses kg, angular frequencies rad/s.
name: paper_cylinder
description: The paper's cylinder, r = 2.5 m, h = 0.5 m, floating at half its height, in heave
geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}
water_depth: infinite
rho: 1030.0           # kg/m3, the paper's sea water
g: 9.81               # m/s2
dofs: [heave]
mass: equilibrium     # kg: rho times the displaced volume
travel: 2.0           # m, the buoy's heave limit |z| <= 2 m (as the paper's)
# The BEM grid runs to 8 rad/s, where the heave damping has fallen to 1 % of its peak, so that the
# radiation memory (the impulse response) is not cut short; the waves may go to 5 rad/s (periods 1.26
# to 63 s: the paper's 1.5 s and 3.5 s and the sea states of a site), where the excitation agrees with
# the damping (Haskind) within 4 %.
frequencies: {min: 0.1, max: 8.0, count: 80}
waves: {max: 5.0}
# radial, azimuthal, vertical panels: 2 688 below the waterline; a lid 5 cm down removes the irregular
# frequencies of the interior (the first at 6.3 rad/s)
mesh: {resolution: [24, 96, 8], lid: -0.05}
