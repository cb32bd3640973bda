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
    # a free drop: the renormalised pressure gradient (exact for a linear pressure up to the
    # surface) with its net force and torque removed, the Dirichlet pressure at the particle
    # centres and the surface at the outer layer's half thickness (fluid/terms.py, fluid/step.py;
    # paper/rotating.md section 19): the equilibrium shapes within 0.1 % of H - 1 at a/12 where
    # normal_area_torque_free (the pair form, torque removed) was 10-20 % too round at Sigma >= 0.2
    boundary_pressure: renormalised_free
    # the golden-spiral shells: their second moments at rest are isotropic to 2e-5 in H, where the
    # ring shells' (the default) are off by -3.2e-3, -1.6e-3, +8e-5, +3.3e-4 at a/6, a/8, a/12,
    # a/16 with the ring count of each shell, a sign-changing error of the measured H that hid
    # the shapes' convergence (paper/rotating.md section 20).  Their handedness spins a drop
    # under an axisymmetric load only through a net torque, which renormalised_free removes
    lattice: spherical_shells
  end_time: 0.025
  snapshot_interval: 5.0e-3
