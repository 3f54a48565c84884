# A saddle (hyperbolic-paraboloid) patch, z = k (u^2 - v^2) over u, v in [-3, 3] m, given in
# parametric form xi = u, eta = v, zeta = k (u^2 - v^2). The numbers (k, the patch size, mu) are
# chosen by legforce as plausible values for a gentle saddle; they are not from the seeds.
kind: parametric
description: >
  Saddle patch 6 m x 6 m centred on the origin: rising along x, falling along y, curvature
  2k = 0.06 1/m, heights within +/- 0.27 m and slopes up to about 10 degrees at the edges.
provenance: >
  k = 0.03 1/m, the 6 m x 6 m patch and mu = 0.6 are plausible values chosen by legforce, not
  from the seeds. The seed 001 text only names the parametric form xi(u, v), eta(u, v), zeta(u, v)
  and the normal from the Jacobians A, B, C (seed-math 2.3).
mu: 0.6
xi: "u"
eta: "v"
zeta: "k*(u**2 - v**2)"
params:
  k: 0.03   # [1/m]
u: [-3, 3]
v: [-3, 3]
flip_normal: false
