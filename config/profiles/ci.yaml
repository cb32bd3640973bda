# The ci profile: a reduced study CI runs (`snakemake --cores 2 --config profile=ci`;
# tests/test_pipeline.py). What it changes against full.yaml, and why:
# - coupled runs at a/6 (~900 particles, not ~7 200) and 6 mm DPSM wall cells: the drop's
#   numbers keep their bands (data/reference/tolerances.yaml says where a band differs);
#   the full 50 ms, so that the settled-H window 35-50 ms exists;
# - three radii for Fig. 11;
# - the cross-check's 1D/2D reductions only (exact for the empty box; the full profile shows
#   3D == 1D to round-off), the scene's DPSM spacing and one coarser one;
# - about a quarter of the accuracy sweeps; no MPS resolution study (it needs a/12).
coupled_runs:
  particles_per_radius: 6
  end_time: 0.05
  set: {numerics.dpsm.wall_source_spacing: 6.0e-3}

radius_sweep:
  radii_mm: [0.6, 1.0, 1.5]
  end_time: 0.01

crosscheck:
  kwave_f1_ppw: [4.0, 8.0]
  kwave_f2_ppw: [8.0]
  kwave_f2_map_ppw: 8.0
  kwave_f2_map_cfl: 0.3
  kwave_cfl: 0.3
  kwave_3d: false
  kwave_3d_f1_ppw: 8.0
  kwave_3d_f2_ppw: 8.0
  eta_3d: 1.0e-2
  dpsm_spacings: [5.0e-3]
  dpsm_f2_spacings: []

accuracy:
  walls:
    - {knob: wall_source_spacing, values: [7.0e-3, 5.0e-3, 4.0e-3],
       fixed: {wall_source_offset: 4.5e-3, wall_points_per_cell: 2}}
    - {knob: wall_source_offset, values: [3.15e-3, 4.5e-3, 6.0e-3],
       fixed: {wall_source_spacing: 4.0e-3, wall_points_per_cell: 2}}
    - {knob: wall_points_per_cell, values: [1, 2, 3],
       fixed: {wall_source_spacing: 4.0e-3, wall_source_offset: 4.5e-3}}
    - article
  drop:
    - {knob: drop_surface_points, values: [72, 288], fixed: {drop_source_offset: 1.5}}
    - {knob: drop_source_offset, values: [article, 0.8, 1.5], fixed: {drop_surface_points: 288}}
  drop_finest: {drop_surface_points: 800, drop_source_offset: 1.5}
  mps_ratios: [5, 6]
  mps_safety: [0.5, 0.9]
  mps_safety_ratio: 5
  mps_semi_implicit: {ratio: 5, time_steps: [2.0e-4], projected: {iterations: 4, time_steps: [2.0e-4]}}
  oscillation_end_time: 0.025
  static_end_time: 0.005
  coupled_ratio: 5
  coupled_intervals_ms: [0.1, 0.2, 0.4]
  coupled_ratios: [4, 5]
  coupled_end_time: 0.005
  mps_convergence: false

# the static equilibrium of each case only (the curves and the loss sweep are ~20 min each)
equilibrium:
  curve: null
  loss_sweep: null

# the fault tests (~20 min) run in the full profile; CI's default suite has the fast fuzz test
# (tests/test_robust.py)
stability:
  fault_tests: false

# The spinning-drop study (issue 14): only with `--config rotating=true` or the target
# `rotating_all`; the reduced profile's points are coarse and short (a/4, a/6, 10 ms).
rotating:
  bonds: [0.1, 0.3]
  ratios: [4, 6]
  end_time: 0.01
  lobes:  # two seeded points either side of the bifurcation at a/4, 15 ms
    bonds: [0.28, 0.35]
    ratios: [4]
    seed: 0.03
    end_time: 0.015
    long:  # a/4, 30 ms: the stage runs, the lobes have not settled
      bond: 0.40
      ratio: 4
      end_time: 0.03
