# Gentle wavy ground, z = a sin(2 pi x / L) cos(2 pi y / L): an egg-crate of bumps and dips.
# The numbers (amplitude, wavelength, domain, mu) are chosen by legforce as plausible values for
# outdoor ground that a ~0.5 m-wide hexapod can stand on; they are not from the seeds.
kind: explicit
description: >
  Gentle egg-crate waves, amplitude 3 cm, wavelength 1.2 m in x and y (steepest slope about
  9 degrees), over a 20 m x 20 m domain centred on the origin.
provenance: >
  Amplitude 0.03 m, wavelength 1.2 m and mu = 0.6 are plausible values chosen by legforce,
  not from the seeds. The seed 001 text only names the explicit form zeta = f(xi, eta).
mu: 0.6
z: "a*sin(2*pi*x/L)*cos(2*pi*y/L)"
params:
  a: 0.03   # amplitude [m]
  L: 1.2    # wavelength [m]
x: [-10, 10]
y: [-10, 10]
