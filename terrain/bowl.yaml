# The inside of a large sphere of radius R = 4 m whose lowest point touches z = 0 at the origin:
# F = (R^2 - x^2 - y^2 - (z - R)^2) / (2 R) > 0 inside (the air). Dividing by 2R makes |grad F|
# close to 1 near the floor. The box keeps the lower bowl only (not the ceiling of the sphere).
# The numbers (R, the box, mu) are chosen by legforce as plausible values; not from the seeds.
kind: implicit
description: >
  Spherical bowl of radius 4 m, floor at z = 0 at the origin, air inside; the terrain is the part
  of the sphere inside x, y in [-3, 3] m and z in [-0.5, 3] m (walls rising to about 20 degrees
  at 1.4 m from the centre and 49 degrees at 3 m).
provenance: >
  R = 4 m, the box and mu = 0.6 are plausible values chosen by legforce, not from the seeds. The
  seed 001 text only names the implicit form F(xi, eta, zeta) = 0.
mu: 0.6
F: "(R**2 - x**2 - y**2 - (z - R)**2) / (2*R)"
air: positive
params:
  R: 4.0   # sphere radius [m]
x: [-3, 3]
y: [-3, 3]
z: [-0.5, 3]
