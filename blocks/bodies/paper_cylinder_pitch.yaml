# The paper's cylinder in heave and pitch (about its centre of mass, at the waterline: a uniform solid
# floating at half its height). Pitch stiffness rho g (I_wp + V z_b) - m g z_g from the hydrostatics.
name: paper_cylinder_pitch
description: The paper's cylinder, r = 2.5 m, h = 0.5 m, floating at half its height, in heave and pitch
geometry: {type: cylinder, radius: 2.5, height: 0.5, draft: 0.25}
water_depth: infinite
rho: 1030.0
g: 9.81
dofs: [heave, pitch]
mass: equilibrium     # kg; the pitch inertia of the uniform solid about its centre, m (3 r^2 + h^2) / 12
travel: 2.0
frequencies: {min: 0.1, max: 8.0, count: 80}   # as paper_cylinder.yaml
waves: {max: 5.0}
mesh: {resolution: [24, 96, 8], lid: -0.05}
