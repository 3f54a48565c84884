# Straight stairs, 5 steps of 165 mm riser and 280 mm tread, climbing towards +x.
# The solid lies below and behind the profile: lower floor z = 0 before the first riser
# (x = 0.8 m), a top landing at z = 0.825 m that extends to infinity after the last riser.
kind: stairs
description: >
  The KAIST indoor stair of the stair-climbing wheeled robot (seed 000): riser 0.165 m,
  tread 0.28 m, 5 steps, first riser at x = 0.8 m, 5 mm nosing radius.
provenance: >
  The seed 000 text reports the KAIST indoor stair as "length and height is 165 mm and 280 mm";
  legforce reads this as riser (height) 165 mm and tread (length) 280 mm, as for the test stair
  (terrain/stairs.yaml), because a 280 mm riser over a 165 mm tread is not a real stair. This
  reading is an inference, not something the paper states. The number of steps (5), the start
  x = 0.8 m, the nosing radius 5 mm and mu = 0.6 are plausible values chosen by legforce.
mu: 0.6
riser_height: 0.165     # [m]
tread_length: 0.28      # [m]
steps: 5                # number of risers
start: 0.8              # [m] distance of the first riser from origin, along the climbing direction
nosing_radius: 0.005    # [m] rounded tread edges; 0 = sharp
uphill_azimuth_deg: 0   # climbing direction, +x
origin: [0, 0, 0]       # a point of the lower floor [m]
# width: 1.2            # [m] finite extent across (leave out for an infinite stair)
