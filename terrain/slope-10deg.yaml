# A plane rising 10 degrees towards +x (the walking direction).
kind: plane
description: Inclined plane, 10 degrees, rising towards +x, through the origin.
provenance: >
  10 degrees is a test slope chosen by legforce (the seed 001 example speaks of a maximum
  platform inclination of 0.174533 rad = 10 deg); mu = 0.6 is a plausible value, not the paper's.
mu: 0.6
point: [0, 0, 0]
slope_deg: 10
uphill_azimuth_deg: 0
