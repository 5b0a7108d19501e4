# The IEA-OES Task 10 sphere: radius 5 m, floating half immersed, in heave.
# A lid at z = -0.25 m removes the irregular frequencies of the interior (the first at 2.2 rad/s).
name: sphere_r5
description: Sphere of radius 5 m floating half immersed (IEA-OES Task 10), in heave
geometry: {type: sphere, radius: 5.0, draft: 5.0}
water_depth: infinite
rho: 1030.0
g: 9.81
dofs: [heave]
mass: equilibrium     # kg: rho 2/3 pi r^3
travel: 4.0           # m
frequencies: {min: 0.1, max: 2.5, count: 50}
mesh: {resolution: [48, 96], lid: -0.25}
