# The IEA-OES Task 10 sphere: radius 5 m, floating half immersed, in heave.
# A lid at z = -0.25 m removes most of the irregular frequencies of the interior (the first at 2.2 rad/s).
name: sphere_r5
description: Sphere of radius 5 m floating half immersed (IEA-OES Task 10), in heave
geometry: {type: sphere, radius: 5.0, draft: 5.0}
water_depth: infinite
rho: 1030.0
g: 9.81
dofs: [heave]
mass: equilibrium     # kg: rho 2/3 pi r^3
travel: 4.0           # m
# the BEM grid to 4 rad/s (the damping falls to 3 % of its peak); waves to 2.5 rad/s (periods >= 2.5 s),
# below the irregular frequencies the lid leaves (Haskind within 3 % there)
frequencies: {min: 0.1, max: 4.0, count: 60}
waves: {max: 2.5}
mesh: {resolution: [48, 96], lid: -0.25}
