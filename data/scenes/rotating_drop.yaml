# Issue 14: a free drop in solid-body rotation settling to its rotating equilibrium shape
# (Chandrasekhar 1965; validation/rotating_drop.py).  The spin and the starting spheroid are
# set per rotational Bond number by validation/rotating_study.py (--set overrides): the start
# has the equilibrium's moment of inertia and angular momentum, so only a small
# non-spheroidal part of the shape is left to relax.  50 cSt (glycerol-water is 20 cSt at the
# article's temperature; the equilibrium shapes do not depend on nu): the l = 2 transient then
# decays with a^2/(5 nu) = 4 ms instead of 10 ms (paper/rotating.md section 9).
name: rotating_drop
description: Free glycerol drop spinning about z at a set rotational Bond number, no gravity, no acoustics.
box:
  size: [0.126, 0.126, 0.0283]        # m; the article's box (no acoustic field here)
medium:                               # air, Table 1 (used by air drag only)
  density: 1.29
  sound_speed: 340.0
  kinematic_viscosity: 15.1e-6
drop:
  radius: 1.0e-3                      # m: the equivalent-sphere radius a of Sigma
  centre: [0.0, 0.0, 0.0]
  model: fluid
  material:
    density: 1260.0
    sound_speed: 1900.0
    surface_tension: 63.4e-3          # N/m
    kinematic_viscosity: 50.0e-6      # m^2/s (see above)
  initial:
    spin: [0.0, 0.0, 283.74]          # rad/s: Sigma = 0.2 (rotating_study sets it)
    deformation_l2: -0.1374           # the spheroid with the equilibrium's I at Sigma = 0.2
drives: {}
effects: [surface_tension, viscosity]
numerics:
  mps:
    particle_spacing: null
    # a free drop: the surface pressure's net torque is a discretisation error, removed (fluid/
    # terms.py; a two-lobed drop keeps its L to 1e-5 instead of losing 2 % in 20 ms at a/6)
    boundary_pressure: normal_area_torque_free
  end_time: 0.025
  snapshot_interval: 5.0e-3
