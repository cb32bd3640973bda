# The full profile: the study at the article's settings (`snakemake --cores 2`).
# Everything a profile decides is in this file (schema: workflow/schemas/profile.schema.yaml);
# the tolerance bands it is judged by are in data/reference/tolerances.yaml (a band's `ci:`
# entry says where the reduced profile is judged differently, and why).

# The coupled DPSM-MPS runs (Figs. 8-10): each is its scene file with these overrides
# (`levdrop run SCENE --set KEY=VALUE`): MPS spacing = radius / particles_per_radius (the
# study: a/12, STUDY section 6), numerics.end_time, and any further scene keys under `set`.
coupled_runs:
  particles_per_radius: 12
  end_time: 0.05
  set: {}

# Fig. 11: alpha_L (slope of omega_L over the first 10 ms) against the initial radius; each
# radius is the radius-sweep scene (config.yaml) with drop.radius replaced, at the coupled
# runs' resolution.
radius_sweep:
  radii_mm: [0.6, 0.8, 1.0, 1.15, 1.3, 1.5]
  end_time: 0.01

# The three-way acoustic cross-check (validation.crosscheck, paper/crosscheck.md): which
# k-Wave and DPSM legs run. ppw = requested points per wavelength (the realised values round
# the cells up to an even, FFT-friendly count). The 3D f1 box (108x108x24, 1215 steps,
# ~3.5-4 min) runs at eta_3d in all three solvers (the scene's eta needs ~25 min in 3D).
crosscheck:
  kwave_f1_ppw: [4.0, 6.0, 8.0, 12.0, 16.0]   # 1D z runs at the scene's eta (acceptance 1, cost sweep)
  kwave_f2_ppw: [4.0, 8.0, 16.0]              # 2D x-y runs at the scene's eta
  kwave_f2_map_ppw: 8.0                       # the 2D run on the maps (realised 12 ppw)
  kwave_f2_map_cfl: 0.1                       # smaller dt: k-Wave's absorption lag ~ eta omega dt / 2
  kwave_cfl: 0.3
  kwave_3d: true
  kwave_3d_f1_ppw: 8.0
  kwave_3d_f2_ppw: 16.0
  eta_3d: 1.0e-2
  dpsm_spacings: [7.0e-3, 5.0e-3, 3.5e-3, 2.8e-3]   # m, besides the scene's own (first, on the maps)
  dpsm_f2_spacings: [7.0e-3, 5.0e-3, 3.5e-3]

# What accuracy costs (validation.accuracy, paper/accuracy.md): <= ~3 min of one core per stage.
# A series varies `knob` over `values` with the scene keys in `fixed` held; "article" is the
# article's reading (walls: r_s = lambda1/6 = 3.15 mm, 2 pi r_s^2 = h^2, point collocation;
# drop: r_s = a/12 behind 288 points, 0.399 point spacings). Drop source offsets are in mean
# point spacings h_D = sqrt(4 pi a^2 / N).
accuracy:
  walls:
    - {knob: wall_source_spacing, values: [7.0e-3, 6.0e-3, 5.0e-3, 4.0e-3, 3.5e-3, 3.0e-3],
       fixed: {wall_source_offset: 4.5e-3, wall_points_per_cell: 2}}
    - {knob: wall_source_offset, values: [2.0e-3, 3.15e-3, 4.5e-3, 6.0e-3],
       fixed: {wall_source_spacing: 4.0e-3, wall_points_per_cell: 2}}
    - {knob: wall_points_per_cell, values: [1, 2, 3, 4],
       fixed: {wall_source_spacing: 4.0e-3, wall_source_offset: 4.5e-3}}
    - {knob: wall_source_spacing, values: [7.0e-3, 6.0e-3, 5.0e-3, 4.0e-3, 3.5e-3],
       fixed: {wall_source_offset: 4.5e-3, wall_points_per_cell: 3}}
    - {knob: wall_source_offset, values: [3.15e-3, 4.5e-3, 6.0e-3, 7.5e-3],
       fixed: {wall_source_spacing: 5.0e-3, wall_points_per_cell: 3}}
    - article
  drop:
    - {knob: drop_surface_points, values: [72, 128, 200, 288, 450], fixed: {drop_source_offset: 1.5}}
    - {knob: drop_source_offset, values: [article, 0.6, 0.8, 1.0, 1.5, 2.5], fixed: {drop_surface_points: 288}}
    - {knob: drop_source_offset, values: [article, 0.6, 0.8, 1.0, 1.5], fixed: {drop_surface_points: 72}}
  drop_finest: {drop_surface_points: 1152, drop_source_offset: 1.5}
  # MPS spacing (a/l0) and time-step safety factors against the exact l = 2 mode and the
  # Laplace pressure; the coupled run's interval and spacing against its finest run
  # (validation.accuracy_drop). Every point is one `levdrop run` job.
  mps_ratios: [6, 8, 10, 12]
  mps_safety: [0.25, 0.5, 0.9]
  mps_safety_ratio: 8
  # the semi-implicit surface tension (fluid/capillary.py) at a/12 beyond the explicit step's
  # capillary limit (43 us there): 1, 2 and 4 sub-steps per coupling interval; and with the
  # exact projection (fluid/projection.py) at one step per interval and at twice that
  mps_semi_implicit:
    ratio: 12
    time_steps: [5.0e-5, 1.0e-4, 2.0e-4]
    projected: {iterations: 4, time_steps: [2.0e-4, 4.0e-4]}
  oscillation_end_time: 0.025
  static_end_time: 0.01
  coupled_ratio: 8
  coupled_intervals_ms: [0.1, 0.2, 0.4, 0.8]
  coupled_ratios: [6, 8, 12]
  coupled_end_time: 0.01
  # the l = 2 resolution study (figure and orders) from the spacing series; needs a/12
  mps_convergence: true

# The static equilibrium (issue 11; validation.equilibrium_study, paper/equilibrium.md): every
# profile solves each case beside its coupled run; the full profile also continues H(A) and
# z_eq(A) to the folds (steps of the arclength continuation, step size in scaled units) and sweeps
# the cavity loss factor over the Fig. 11 radii.
equilibrium:
  curve: {steps: 40, step_size: 0.06}
  loss_sweep:
    etas: [3.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2]
    radii_mm: [0.6, 0.8, 1.0, 1.15, 1.3, 1.5]

# the fault tests of issue 12 (tests/test_faults.py: kills at >= 20 instants and resume, a full
# disk, concurrent runs, the CLI fuzz; ~20 min) run with the stability suite
stability:
  fault_tests: true

# The spinning-drop study (issue 14, validation.rotating_study, paper/rotating.md section 13):
# free drops started at the rotating equilibrium at each Sigma0 and spacing a / ratio, 25 ms
# (six l = 2 decay times at 50 cSt); ~80-130 s per a/12 point, ~300 s per a/16 point (17 139
# particles: the finest spacing shows where the error's convergence stalls, at Sigma0 0.3,
# paper/rotating.md section 20). Runs only with `--config rotating=true` or the target
# `rotating_all` (with the lobes below: 22 min on 2 cores, 2026-12-18).
rotating:
  bonds: [0.1, 0.2, 0.3]
  ratios: [6, 8, 12, 16]
  end_time: 0.025
  # the two-lobed bifurcation (paper/rotating.md sections 17, 19): points seeded with the m = 2
  # shape (e = 0.03), 40 ms; the sign of the envelope's growth rate from 10 ms on says stable or
  # not, the pairs either side of the theory's 0.3135 bracket the MPS onset (~30 s per a/8 and
  # ~130 s per a/12 point on one core)
  lobes:
    bonds: [0.28, 0.30, 0.33, 0.35]
    ratios: [8, 12]
    seed: 0.03
    end_time: 0.04
    long:  # past the bifurcation until the lobes settle: 200 ms at a/8, ~5 min on one core
      bond: 0.40
      ratio: 8
      end_time: 0.2
