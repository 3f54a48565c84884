# Round tube sizes for `legforce size --catalogue round_tubes` (or a copy of this file by path).
#
# SOURCE: legforce's choice of common sizes, not a supplier's list: metric outer diameter x wall
# [m] as commonly stocked in drawn aluminium tube (6060/6061/6063: 6-50 mm, walls 1-3 mm) and
# in roll-wrapped or pultruded carbon-fibre tube (4-25 mm, walls 0.5-1.5 mm). The sizes are
# material-independent: `--material` says what the tube is made of. Check a supplier's list
# before ordering.
source: legforce's choice of common metric round tube sizes (aluminium and CFRP)
sizes:
  - {outer_diameter: 0.004, wall: 0.0005}
  - {outer_diameter: 0.005, wall: 0.0005}
  - {outer_diameter: 0.005, wall: 0.001}
  - {outer_diameter: 0.006, wall: 0.0005}
  - {outer_diameter: 0.006, wall: 0.001}
  - {outer_diameter: 0.008, wall: 0.0005}
  - {outer_diameter: 0.008, wall: 0.001}
  - {outer_diameter: 0.010, wall: 0.0005}
  - {outer_diameter: 0.010, wall: 0.001}
  - {outer_diameter: 0.010, wall: 0.0015}
  - {outer_diameter: 0.012, wall: 0.001}
  - {outer_diameter: 0.012, wall: 0.0015}
  - {outer_diameter: 0.014, wall: 0.001}
  - {outer_diameter: 0.015, wall: 0.0015}
  - {outer_diameter: 0.016, wall: 0.001}
  - {outer_diameter: 0.016, wall: 0.0015}
  - {outer_diameter: 0.016, wall: 0.002}
  - {outer_diameter: 0.018, wall: 0.001}
  - {outer_diameter: 0.018, wall: 0.0015}
  - {outer_diameter: 0.020, wall: 0.001}
  - {outer_diameter: 0.020, wall: 0.0015}
  - {outer_diameter: 0.020, wall: 0.002}
  - {outer_diameter: 0.022, wall: 0.0015}
  - {outer_diameter: 0.022, wall: 0.002}
  - {outer_diameter: 0.025, wall: 0.0015}
  - {outer_diameter: 0.025, wall: 0.002}
  - {outer_diameter: 0.030, wall: 0.002}
  - {outer_diameter: 0.030, wall: 0.003}
  - {outer_diameter: 0.032, wall: 0.002}
  - {outer_diameter: 0.035, wall: 0.002}
  - {outer_diameter: 0.040, wall: 0.002}
  - {outer_diameter: 0.040, wall: 0.003}
  - {outer_diameter: 0.050, wall: 0.002}
  - {outer_diameter: 0.050, wall: 0.003}
