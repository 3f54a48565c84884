# Flat horizontal ground, z = 0.
kind: plane
description: Flat horizontal ground through the origin.
provenance: mu = 0.6 is a plausible rubber-foot-on-concrete value chosen by legforce, not from the seeds.
mu: 0.6
point: [0, 0, 0]
normal: [0, 0, 1]
