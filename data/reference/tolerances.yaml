# How every metric of the study is judged (levdrop.metrics.gate), with the reason.
#
# Each metric name (or a pattern with "*": every metric it matches; exact names win) has
#   - a band: min / max, or rel (|value / theory - 1| <= rel) -> pass or FAIL; or
#   - status: explained    (differs for the reason given; explained_by: the gated checks that
#                            show it, each of which must pass), or
#     status: pending      (as explained, the check is being built: issue), or
#     status: unexplained  (what is known and what is not), or
#     status: measured     (no reference: a cost, a diagnostic, an input of another check);
#   - reason: why (always);
#   - article: for a metric that carries one of the article's numbers, how it compares with
#     it: status agrees (rel), explained (explained_by; factor + factor_rel when the
#     explanation predicts the article's number), pending (issue) or unexplained; reason.
#   - summary: a few words for the report's first screen (optional).
#   - optional: true for a pattern whose metrics exist only when the user asks for them (a user
#     sweep); any other entry that no metric matches fails the gate.
# A `ci:` entry replaces keys under the reduced CI profile, with its own reason.
# The gate fails on a metric with no entry here and on an article number without a status.

# ---------------------------------------------------------------- Fig. 6: the sound fields (DPSM)
check1_f1_empty_box_error:
  max: 0.01
  reason: "DPSM's f1 field in the empty box against the closed-form standing wave, relative RMS of |p| over the interior (> 2 r_s from the walls); the wall sources' lattice ripple at the study's 4 mm cells is 0.5 % (paper/dpsm.md): 1 % leaves a factor 2"
  summary: "DPSM against the exact standing wave (band 1 %)"
check2_f2_empty_box_error:
  max: 0.02
  reason: "DPSM's rotating f2 field (two first-order modes 90 degrees apart) in the empty box against the closed form, relative RMS of |p|; 2 %: the same ripple on a field 14x longer in wavelength, whose node at the centre makes the relative error larger"
  summary: "DPSM against the exact rotating field (band 2 %)"
check5_velocity_error:
  max: 1.0e-4
  reason: "eq. 6 against central differences of eq. 5; truncation (kappa h)^2/6 ~ 3e-6 at h = 1e-3 r_min, round-off eps/(kappa h) ~ 1e-13: 1e-4 leaves a factor 30 of margin"
check5_gradient_error:
  max: 1.0e-4
  reason: "grad u against central differences of u, same truncation argument"

# ---------------------------------------------------------------- Fig. 7a: radiation pressure of f1
check3_prad_series_error:
  max: 0.03
  reason: "P_rad of DPSM on the rigid initial drop against the exact partial-wave series of a rigid sphere in the wave the cavity has with the drop, max error over max |P_rad|; the free-field series leaves out the closed box reverberating the drop's scattered field, which is NOT below 1 %: at eta = 1e-3 the DPSM P_rad at the bottom or sides differs from the series in the empty-box wave by up to 4.3 % at a = 1.0 mm (0.9 % at 0.6 mm, 9.6 % at 1.3 mm), up to 1.0 % at eta = 1e-2 (paper/equilibrium.md section 5); 3 % holds at the article's a = 1.0 mm with the amplitude correction only"
check3_prad_series_error_empty_box_wave:
  status: measured
  reason: "the same against the series in the empty-box wave: the drop detunes the near-resonant cavity (cavity_amplitude_change_by_drop), and this reads that detuning as an error; the check is check3_prad_series_error, against the wave the cavity has with the drop"
cavity_amplitude_change_by_drop:
  status: measured
  reason: "how much the drop changes the f1 standing-wave amplitude of the near-resonant box; set by the stated loss (eta = 1e-3), which the article does not give: no reference"
prad_bottom_article_a1p0:
  rel: 0.09
  reason: "P_rad at the bottom pole against the rigid-sphere series in the empty-box wave: check3's 3 % of max |P_rad| is 1.1 Pa, 7 % of this 16 Pa, plus the empty-box wave's 2 x 0.8 % (P_rad ~ p^2, cavity_amplitude_change_by_drop): 9 %"
  article:
    status: unexplained
    reason: "the article's +13.7 Pa is 12 % below ours and 14 % below the exact rigid-sphere series in the same wave, which ours matches within 2 % here (check3: 2.5 % of max |P_rad| over the whole drop). The article states neither its losses, its drive normalisation nor its number of drop sources; with sources a/12 behind 288 points (the 2 pi r_s^2 = area pairing) DPSM misses the series by 24 % (accuracy table, drop setting 288/0.4), so a setting like the article's can make such a difference, but which one it used cannot be checked"
    summary: "the article is below the exact series, which ours follows"
prad_side_article_a1p0:
  rel: 0.05
  reason: "mean P_rad on the equator against the series in the empty-box wave: check3's 1.1 Pa is 3.3 % of this 34 Pa, plus the empty-box wave's 1.6 %: 5 %"
  article:
    status: agrees
    rel: 0.05
    reason: "within our own band against the exact series (5 %); the article's -36 Pa is read to the pascal"
    summary: "read to the pascal; within our 5 % band against the exact series"
prad_bottom_article_a1p3:
  rel: 0.09
  reason: "as a = 1.0 mm: P_rad at the bottom pole against the series in the empty-box wave"
prad_side_article_a1p3:
  status: unexplained
  reason: "the equator mean is 9.6 % more negative than the series in the empty-box wave (at a = 1.0 mm: 4.3 %, within its band; the bottom value agrees within 2 % at both radii). The 1.3 mm drop has 2.2x the volume and detunes the cavity more, which the empty-box series leaves out, but the cavity-corrected series (check3) is computed for the a = 1.0 mm drop only: not yet shown"

# ---------------------------------------------------------------- Fig. 7b: Reynolds shear of f2
accel_max_article_a1p0:
  rel: 0.03
  reason: "the largest surface acceleration tau_R/((4/3) rho_L dr) against eqs. 3-4 in closed form on a rigid sphere in the uniform rotating field ((k2 a)^2 = 6e-4 neglected); a pointwise value, so DPSM's pointwise error on the drop (check3: 2.5 % of the maximum) rather than its integrated torque error (0.4 %) sets the band: 3 %"
  article:
    status: explained
    explained_by: [check4_torque_error_1p0mm]
    factor: 1.41421356
    factor_rel: 0.03
    reason: "the article's value is sqrt(2) x ours (within the +-3 % its two digits carry): what eq. 4 gives with the boundary-layer depth sqrt(2 nu0/omega) in place of sqrt(nu0/omega) = delta/sqrt(2) (paper/radiation_stress.md section 6). Our tau_R integrates to the energy-route torque (check4); a tau_R sqrt(2) larger would integrate to 2x the article's own eq. 14, so the article's Fig. 7b and its eq. 14 cannot both hold"
    summary: "×√2: the article's boundary-layer depth √(2ν0/ω) in place of √(ν0/ω)"
accel_max_article_a1p3:
  rel: 0.03
  reason: "as a = 1.0 mm, against the closed form on the rigid sphere"
tau_polar_over_azimuthal_*:
  rel: 0.03
  reason: "the polar (meridional) part of tau_R against its azimuthal (torque) part, area-weighted RMS ratio, against the closed form on a rigid sphere in the uniform circular field (1/sqrt(5) = 0.447: both parts carry the same prefactor, the polar one |cos theta| times the azimuthal one; paper/radiation_stress.md section 6b); 3 % as the pointwise maximum above"
levitation_force_over_weight_*:
  status: measured
  reason: "net vertical radiation force at the start position (1.5 mm below the node) over the weight; above 1 the drop rises towards the levitation height (levitation_height_*), where the force balances; at the start there is no reference value"
alpha_z_article_*:
  rel: 0.05
  reason: "initial angular acceleration of the rigid drop from DPSM's Reynolds shear at the scene's own collocation points, against the boundary-layer torque from energy (paper/radiation_stress.md section 5); 5 % as check 4"
  summary: "DPSM torque against the boundary-layer theory (band 5 %)"
alpha_z_eq14_article_*:
  status: measured
  reason: "eq. 14 as printed, evaluated for the scene: a formula, not a measurement; sqrt(2) below the boundary-layer torque because it uses sqrt(nu0/omega) where the energy balance gives delta = sqrt(2 nu0/omega); shown beside it"

# ---------------------------------------------------------------- torque on the rigid sphere (Fig. 11)
check4_torque_error_*:
  max: 0.05
  reason: "DPSM's Reynolds-shear torque on a rigid sphere against the boundary-layer torque from energy (dissipated power over omega; paper/radiation_stress.md section 5), an independent derivation; 5 % covers DPSM's field error near the drop at every radius of Fig. 11"
  summary: "DPSM torque against the boundary-layer theory (band 5 %)"
check4_reversal:
  min: -1.02
  max: -0.98
  reason: "flipping the phase of the f2 faces reverses the torque (T ~ sin dphi); 2 % covers the DPSM error of the two separate solves"
check4_zero_phase:
  max: 0.01
  reason: "at zero phase difference the field does not rotate and the torque vanishes (sin 0 = 0); 1 % of the 90-degree torque covers the DPSM noise"
article_drop_offset_torque_ratio:
  status: measured
  reason: "the torque with the article's drop sources (a/12 behind 288 points, 0.4 point spacings) over the boundary-layer torque: why the study puts them 1.5 point spacings behind; a diagnostic of the article's setting"

# ---------------------------------------------------------------- cross-check: closed form, DPSM, k-Wave
crosscheck1_kwave_f1_axis_error:
  max: 0.02
  reason: "k-Wave's f1 against the closed form, relative RMS of |p| along the axis, at >= 8 grid points per wavelength (its first-order absorption lag, paper/crosscheck.md section 3)"
crosscheck1_kwave_f1_node_error:
  max: 0.1
  reason: "k-Wave's f1 pressure nodes within 0.1 mm of the closed form's (mm), 1/200 of the wavelength"
crosscheck2_dpsm_kwave_f1_plane_error:
  max: 0.02
  reason: "DPSM against k-Wave, |p| of f1 on the central x-z plane: two independent solvers, each within 1 % of the closed form"
crosscheck2_dpsm_kwave_f2_plane_error:
  max: 0.03
  reason: "DPSM against k-Wave, |p| of f2 on the central x-y plane (its centre is a node, where relative errors grow)"

# ---------------------------------------------------------------- the coupled runs: Figs. 8-10
settled_H_a1p0:
  status: explained
  explained_by: [quasi_static_vs_coupled_H_a1p0]
  reason: "the mean aspect ratio over 35-50 ms; the drop swings vertically in the trap in that window and its shape follows its height, so its reference is the static equilibrium at the heights it passes (quasi_static_vs_coupled_H, the second method of issue 11), which it matches; the static equilibrium at rest sits 0.4 mm lower, with H - 1 10 % smaller (equilibrium_vs_coupled_H)"
  summary: "the static equilibrium at the drop's height (a second method) gives the same shape"
  article:
    status: explained
    explained_by: [quasi_static_vs_coupled_H_a1p0]
    reason: "H - 1 is 45 % above the literature's (0.29 against 0.20), and the static equilibrium in the same field agrees with our run (quasi_static_vs_coupled_H): the difference is the field, not the dynamics. The static equilibrium reaches H = 1.2 at a drive of 3.37 kPa (equilibrium_amplitude_for_article_H_a1p0, full profile), 6.5 % below the stated 3.6 kPa, while the 1.3 mm literature value needs 3.56 kPa: no single drive normalisation gives both literature values (paper/equilibrium.md section 3); H - 1 grows as P^2, so a few per cent of unstated amplitude make the difference"
    summary: "our run = our static equilibrium; the literature's H needs a 6.5 % weaker drive"
settled_H_a1p3:
  status: explained
  explained_by: [quasi_static_vs_coupled_H_a1p3]
  reason: "as a = 1.0 mm; this drop has not settled by 50 ms (settled_H_swing_a1p3: viscous decay time 17-20 ms), so its window mean is a mean over an oscillation; the quasi-static equilibrium along the run's heights is its reference"
  summary: "the static equilibrium at the drop's height gives the same shape; not settled at 50 ms"
  article:
    status: explained
    explained_by: [quasi_static_vs_coupled_H_a1p3]
    reason: "H - 1 is 18 % above the literature's (0.53 against 0.45) and the drop still swings by +-0.05 in the window; the static equilibrium agrees with our run (quasi_static_vs_coupled_H) and reaches the literature's 1.45 at 3.56 kPa (equilibrium_amplitude_for_article_H_a1p3, full profile), 1.2 % below the stated 3.6 kPa"
    summary: "our run = our static equilibrium; the literature's H needs a 1 % weaker drive"
settled_H_swing_*:
  status: measured
  reason: "half the peak-to-peak of H over 35-50 ms: how far from settled the mean H is; the l = 2 mode decays in a^2/(5 nu_L) (10 ms at 1.0 mm, 17-20 ms at 1.3 mm), so the 1.3 mm drop still carries e^-1.75 of its start amplitude at 35 ms"
H_period_a1p0:
  rel: 0.10
  reason: "the fitted period of H(t) against the exact linear l = 2 mode of the free viscous drop (validation.viscous_mode), which MPS alone reproduces within 0.3 % (l2_period_error_a12). This drop is driven: it oscillates about a flattened equilibrium (H - 1 = 0.3-0.5) with 0.1-0.3 of amplitude in H, in a sound field that adds stiffness; both shift the l = 2 frequency of acoustically levitated drops by several per cent, either way (Shi & Apfel 1995, Phys. Fluids 7, 1545): 10 %"
  article:
    status: agrees
    rel: 0.05
    reason: "the article gives about 10 ms, to the millisecond (+-5 %)"
    summary: "about 10 ms, to the millisecond"
H_period_a1p3:
  rel: 0.10
  reason: "as a = 1.0 mm, against the exact viscous mode"
  article:
    status: explained
    explained_by: [H_period_a1p3, l2_period_error_a12]
    reason: "the article's 'about 14 ms' is below the free drop's own period (Lamb 14.7 ms, exact viscous mode 15.0 ms); ours follows the exact mode (band above), as MPS does for the free drop within 0.3 % (l2_period_error_a12): the article's drop oscillated faster than its physics allows, plausibly its 0.2 ms step beyond the capillary limit (STUDY section 5)"
    summary: "the article is below the drop's own theory; ours follows it"
  ci:
    reason: "as the full profile (the a/6 drop: the same band)"
    article:
      status: explained
      explained_by: [H_period_a1p3]
      reason: "the article's 'about 14 ms' is below the free drop's own period (Lamb 14.7 ms, exact viscous mode 15.0 ms); ours follows the exact mode (band above); the free-drop resolution study runs in the full profile only"
alpha_L_a1p0:
  status: explained
  explained_by: [torque_error_a1p0, alpha_L_inertia_error_a1p0]
  reason: "alpha_L is 12 % below the rigid sphere's: the torque is the theory's (torque_error) but the drop flattens and its moment of inertia grows (I_z up to 1.23x the sphere's in the first 10 ms); with its own measured I_z(t) the rigid-sphere torque gives alpha_L within 1.6 % (alpha_L_inertia_error)"
  summary: "below the rigid sphere: the flattened drop's larger inertia, measured"
  article:
    status: unexplained
    reason: "the literature's 8.5 rev/s^2 is Biswas et al.'s measurement, which the article's run followed; the drive amplitudes of that experiment are not given. At 200 Pa the rigid-sphere theory gives 11.4 rev/s^2 (eq. 14 as printed 8.0), and the two literature values cannot both follow one drive amplitude: their ratio alpha(1.0)/alpha(1.3) = 1.85, against 1.3^3 = 2.2 for rigid spheres at fixed amplitudes and 2.9 for our deforming drops"
    summary: "literature measurement of unstated amplitude; no common amplitude fits both radii"
alpha_L_a1p3:
  status: explained
  explained_by: [torque_error_a1p3, alpha_L_inertia_error_a1p3]
  reason: "alpha_L is 32 % below the rigid sphere's: the drop flattens to H = 1.65 within 10 ms and its I_z grows to 1.4x the sphere's; with its own I_z(t) the rigid-sphere torque gives alpha_L within 0.4 % (alpha_L_inertia_error), and the torque is the theory's (torque_error)"
  summary: "below the rigid sphere: the flattened drop's larger inertia, measured"
  article:
    status: unexplained
    reason: "as a = 1.0 mm: the literature's 4.6 rev/s^2 is a measurement of unstated amplitude; no single amplitude fits both radii (ratio 1.85 against 2.2 for rigid spheres)"
    summary: "literature measurement of unstated amplitude"
alpha_L_error_a1p0:
  status: explained
  explained_by: [torque_error_a1p0, alpha_L_inertia_error_a1p0]
  reason: "|alpha_L / rigid sphere - 1|: the flattened drop's moment of inertia (see alpha_L_a1p0)"
alpha_L_error_a1p3:
  status: explained
  explained_by: [torque_error_a1p3, alpha_L_inertia_error_a1p3]
  reason: "|alpha_L / rigid sphere - 1|: the flattened drop's moment of inertia (see alpha_L_a1p3)"
spin_linearity_a1p0:
  min: 0.9
  reason: "the spin-up stays linear for the whole run, omega(end) >= 0.9 alpha_L t_end: air drag's spin-down time is seconds (STUDY section 5) and the MPS forces conserve angular momentum, so only the applied shear changes L_z; the article's spin saturated after 10 ms, a numerical counter-torque; 0.9 leaves room for the oscillating inertia of the deforming drop (omega = L/I)"
  summary: "linear spin-up for the whole run"
spin_linearity_a1p3:
  min: 0.9
  reason: "as a = 1.0 mm"
levitation_height_*:
  status: measured
  reason: "the height where DPSM's radiation force on the rigid sphere balances the weight: the reference of centroid_offset; Gor'kov's small-sphere estimate beside it differs by the finite-size correction of the force (5.5 % weaker at ka = 0.33, paper/radiation_stress.md section 6)"
centroid_z_end_*:
  status: measured
  reason: "the centroid height at the end, the input of centroid_offset (banded)"
centroid_offset_a1p0:
  min: -0.5
  max: 0.5
  reason: "the drop stays levitated: centroid within 0.5 mm (half a radius) of the height where f1's radiation force on the rigid sphere balances the weight; a flattened drop presents more area to the wave and sits higher"
centroid_offset_a1p3:
  min: -0.5
  max: 0.5
  reason: "as a = 1.0 mm"
volume_change_a1p0:
  min: -0.01
  max: 0.01
  reason: "volume within 1 % at the end of the run (incompressible fluid; the MPS number-density drift is corrected)"
volume_change_a1p3:
  min: -0.01
  max: 0.01
  reason: "as a = 1.0 mm"
torque_ratio_*:
  status: measured
  reason: "dL_z/dt over the first 10 ms over the rigid-sphere boundary-layer torque, signed; the check is torque_error (banded)"
torque_error_*:
  max: 0.15
  reason: "dL_z/dt over the first 10 ms against the rigid-sphere boundary-layer torque: the torque is what the theory predicts; the drop's flattening (H - 1 up to 0.3-0.65 in those 10 ms) enters it only through its surface and lever arm. 15 % is the tolerance the coupled study set itself (measured 0.4-1.7 %)"
  summary: "dL_z/dt against the rigid-sphere torque (band 15 %)"
alpha_L_inertia_error_*:
  max: 0.15
  reason: "alpha_L against the rigid-sphere torque over the drop's own moment of inertia I_z(t) = L_z/omega_z measured on the particles (validation.measures.inertia_alpha): once the inertia is counted, alpha_L departs from the theory only as the torque does, so the torque's 15 %"
inertia_ratio_*:
  status: measured
  reason: "I_z implied by torque over alpha_L, against the sphere's; the spheroid estimate mean H^(2/3) beside it is a guide only (the slope of omega = L/I over a window where I grows weights the later, flatter shapes: 1.47 against 1.24 at a = 1.3 mm); the inertia explanation is checked by alpha_L_inertia_error with the measured I_z(t)"
coupling_cost_*:
  status: measured
  reason: "wall time per coupling interval on a shared machine: a cost, no reference"
rim_speed_a1p0:
  rel: 0.10
  reason: "the rim's azimuthal speed against solid-body rotation at the drop's own final spin rate: the shear drives the surface and viscosity carries it inwards in a^2/nu_L = 50 ms, so at 50 ms the rim still leads the mean rotation by a few per cent: 10 %"
  article:
    status: explained
    explained_by: [spin_linearity_a1p0, torque_error_a1p0]
    reason: "the article's spin saturated after about 10 ms (a numerical counter-torque, its authors say); ours grows linearly for all 50 ms at the theory's torque (spin_linearity, torque_error), so the rim moves 2.8x faster than the article's ~1 mm/s at 50 ms"
    summary: "the article's spin saturated after 10 ms; ours grows linearly"

# ---------------------------------------------------------------- Fig. 11: alpha_L against the radius
alpha_L_a1mm:
  status: explained
  explained_by: [torque_error_a1mm, alpha_L_inertia_error_a1mm]
  reason: "below the rigid sphere by the flattened drop's moment of inertia (see alpha_L_a1p0)"
  article:
    status: unexplained
    reason: "the literature's 8.5 rev/s^2 is a measurement of unstated drive amplitude (see alpha_L_a1p0)"
alpha_L_a1.3mm:
  status: explained
  explained_by: [torque_error_a1.3mm, alpha_L_inertia_error_a1.3mm]
  reason: "below the rigid sphere by the flattened drop's moment of inertia (see alpha_L_a1p3)"
  article:
    status: unexplained
    reason: "the literature's 4.6 rev/s^2 is a measurement of unstated drive amplitude (see alpha_L_a1p0)"
  ci: {skip: true, reason: "the reduced profile's radius sweep is 0.6, 1.0 and 1.5 mm"}
alpha_L_a*mm:
  status: explained
  explained_by: [torque_error_a*mm, alpha_L_inertia_error_a*mm]
  reason: "alpha_L against the rigid sphere at each radius of Fig. 11: 7-42 % below it, more for larger drops, which flatten more in the first 10 ms; the torque is the theory's (torque_error) and the drop's own moment of inertia accounts for the rest (alpha_L_inertia_error)"
  summary: "below the rigid sphere: larger drops flatten more, their measured inertia accounts for it"
alpha_L_error_a*mm:
  status: explained
  explained_by: [torque_error_a*mm, alpha_L_inertia_error_a*mm]
  reason: "|alpha_L / rigid sphere - 1| at each radius: the flattened drop's moment of inertia (see alpha_L_a*mm)"

# ---------------------------------------------------------------- the hard cases that must stay stable
stability_failed_cases:
  max: 0
  reason: "every hard case must stay stable (or refuse clearly); each case's check is its test (tests/test_stability.py, the 500 ms run of tests/test_mps_drop.py)"

# ---------------------------------------------------------------- what accuracy costs (paper/accuracy.md)
accuracy_drop_offset_rate_prad:
  min: 4.7
  max: 7.9
  reason: "exponential convergence of P_rad in the drop source depth r_s/h_D (h_D: the spacing of the drop's points): point collocation leaves the ripple exp(-2 pi r_s/h_D) of the drop's source lattice; 2 pi +- 25 %"
accuracy_drop_offset_rate_alpha:
  min: 4.7
  max: 7.9
  reason: "the same ripple theory for the Reynolds-shear torque"
accuracy_drop_default_error_self_prad:
  max: 2.0e-3
  reason: "at the study's 1.5 point spacings the drop is converged (measured 4e-4 against the finest drop, 1152 points): 5x margin"
accuracy_drop_default_error_self_alpha:
  max: 1.0e-3
  reason: "same argument for the torque (measured 1e-4)"
accuracy_drop_default_error_series_off_resonance:
  max: 0.01
  reason: "off the cavity resonance (17 kHz) the rigid-sphere series is exact but for the walls' ~0.5 % field error"
accuracy_drop_default_error_series_18khz:
  status: measured
  reason: "the study's drop setting against the series at 18 kHz: the same number as check3_prad_series_error, banded there"
accuracy_drop_default_error_torque:
  status: measured
  reason: "the study's drop setting against the boundary-layer torque: the same number as check4_torque_error_1p0mm, banded there"
accuracy_walls_cell_averaging_gain_f1:
  min: 2.0
  reason: "averaging the wall condition over 2 x 2 points per cell must beat point collocation at equal sources (measured 3.1x); a regression to point collocation gives 1"
accuracy_walls_cell_averaging_gain_f2:
  min: 2.0
  reason: "as f1 (measured 5.0x)"
accuracy_walls_spacing_order_f1:
  status: measured
  reason: "local order of the f1 error in the wall spacing h at r_s 4.5 mm with 2 x 2 averaging; no algebraic theory (the error is the sources' lattice ripple, exponential in r_s/h, plus the cavity's near-resonance)"
accuracy_walls_cheapest_1pct_cpu_seconds:
  status: measured
  reason: "CPU time of the cheapest wall setting with f1 and f2 within 1 %: a cost, no reference"
accuracy_walls_default_over_cheapest_1pct:
  status: measured
  reason: "the study's wall setting's CPU time over the cheapest 1 % setting: a cost ratio, no reference"
accuracy_kwave_f1_order:
  min: 0.8
  max: 1.3
  reason: "k-Wave at fixed CFL is first order in dt through its absorption lag (paper/crosscheck.md section 3)"

# ---------------------------------------------------------------- the MPS drop alone: resolution study (full profile)
l2_period_error_a12:
  max: 0.05
  reason: "l = 2 period within 5 % at the study resolution a/12, against the exact linear mode of the viscous drop (validation.viscous_mode.viscous_drop_mode)"
  ci: {skip: true, reason: "the resolution study runs a/6-a/12 in the full profile only (a/12 costs minutes)"}
l2_decay_error_a12:
  max: 0.20
  reason: "decay time within 20 % at a/12, against the exact viscous mode (MPS's explicit viscosity near the free surface damps more than the continuum: paper/mps.md)"
  ci: {skip: true, reason: "full profile only"}
l2_period_order:
  min: 0.5
  reason: "the error must fall as the spacing shrinks: log-log slope of |error| against l0 over a/6-a/12 above 0.5 (first order expected; fit-window noise alone spans 1.3-4 for the small a/12 period error)"
  ci: {skip: true, reason: "full profile only"}
l2_decay_order:
  min: 0.5
  reason: "as the period"
  ci: {skip: true, reason: "full profile only"}
# ---- the static equilibrium (issue 11; paper/equilibrium.md)
# The coupled drop is released 0.4 mm below its equilibrium and still swings vertically in the
# acoustic trap (13.5 Hz, damping time ~14 s) during the 35-50 ms window, and its shape follows its
# height: the settled-window H is compared with the quasi-static equilibrium shape at the heights the
# drop passes in that window (centroid held, the same DPSM P_rad on the deformed drop).
quasi_static_vs_coupled_H_a1p0:
  min: -0.03
  max: 0.03
  reason: "issue 11 acceptance: the coupled MPS run's H - 1 (35-50 ms) within 3 % of the equilibrium's at a/12, the equilibrium taken at the heights the drop passes (the static one sits 0.4 mm lower; equilibrium_vs_coupled_H_* is reported beside it)"
  ci: {min: -0.15, max: 0.03, reason: "a/6: the MPS shape's spacing error measured -4.8 % (1.0 mm) and -11.1 % (1.3 mm) of H - 1 against -0.9 % and -1.7 % at a/12 (paper/equilibrium.md, section 4); the band keeps the sign and size of that known error"}
quasi_static_vs_coupled_H_a1p3:
  min: -0.03
  max: 0.03
  reason: "as a = 1.0 mm"
  ci: {min: -0.15, max: 0.03, reason: "as a = 1.0 mm (a/6 measured -11.1 %)"}
equilibrium_H_a1p0:
  status: measured
  reason: "the static equilibrium's aspect ratio (second moments, as MPS measures it) at rest: the reference of the coupled run is the quasi-static equilibrium at the heights the drop passes (quasi_static_vs_coupled_H); the linear small-deformation theory beside it (theory column) is 27 % below in H - 1 at this deformation (paper/equilibrium.md section 2: the departure is second order in the amplitude, tests/test_equilibrium.py)"
  article:
    status: explained
    explained_by: [quasi_static_vs_coupled_H_a1p0]
    reason: "the literature's 1.2 is reached at a 6.5 % weaker drive (see settled_H_a1p0)"
equilibrium_H_a1p3:
  status: measured
  reason: "as a = 1.0 mm"
  article:
    status: explained
    explained_by: [quasi_static_vs_coupled_H_a1p3]
    reason: "the literature's 1.45 is reached at a 1.2 % weaker drive (see settled_H_a1p3)"
equilibrium_z_*:
  status: measured
  reason: "centroid height of the deformed drop in static equilibrium: 0.12 mm (1.0 mm) to 0.24 mm (1.3 mm) above the rigid sphere's (theory column), because the flattened drop presents more area to the wave"
equilibrium_vertical_frequency_*:
  status: measured
  reason: "the vertical trap frequency from the equilibrium's force gradient; the coupled run's first vertical half-period matches it within 1.5 % (paper/equilibrium.md section 4)"
equilibrium_seconds_*:
  status: measured
  reason: "wall time of one static-equilibrium solve on a shared machine: a cost, no reference"
equilibrium_vs_coupled_H_*:
  status: measured
  reason: "the coupled window's H - 1 over the static equilibrium's at rest: the run is released 0.4 mm below its equilibrium and has not settled vertically in 50 ms (trap damping time ~14 s), so this is not the acceptance; quasi_static_vs_coupled_H is"
equilibrium_amplitude_for_article_H_*:
  status: measured
  reason: "the f1 amplitude at which the static equilibrium has the literature's H; the article column is the amplitude the article states (3.6 kPa): the ratio says what the article's normalisation would have to be"
  article:
    status: unexplained
    reason: "the article states a 3.6 kPa drive and shows the literature's H = 1.2 (1.0 mm) and 1.45 (1.3 mm); in the same field model our static equilibrium reaches them at 6.5 % and 1.2 % below 3.6 kPa, so no single amplitude gives both, and the article states neither its normalisation nor its losses. Readings of 3.6 kPa as an r.m.s. value (5.1 kPa amplitude: beyond both shape folds) or as peak-to-peak (1.8 kPa: below both levitation folds) are excluded (paper/equilibrium.md section 4)"
    summary: "no single drive gives both literature H; the article's normalisation is unstated"
  ci: {skip: true, reason: "the H(A) curves and the loss-factor sweep run in the full profile only (about 20 min each on this machine)"}
equilibrium_fold_*:
  status: measured
  reason: "a fold of the static-equilibrium branch in the drive amplitude: below the lower one the field cannot hold the drop, beyond the upper one no static shape exists (break-up); no reference"
  ci: {skip: true, reason: "the H(A) curves and the loss-factor sweep run in the full profile only (about 20 min each on this machine)"}
loss_spread_*:
  status: measured
  reason: "the spread of a headline quantity over the loss factor eta = 3e-4..1e-2 (the cavity loss the article does not state): how much that conclusion depends on our assumed eta = 1e-3 (paper/equilibrium.md section 5)"
  ci: {skip: true, reason: "the H(A) curves and the loss-factor sweep run in the full profile only (about 20 min each on this machine)"}
eta_physical_*:
  status: measured
  reason: "the loss factor of the mode from the walls' viscous and thermal boundary layers (Kirchhoff) and air absorption (ISO 9613-1, 20 C, 50 % RH) of a sealed rigid box: a lower bound (transducers and leaks lose more), against the scenes' assumed 1e-3"
  ci: {skip: true, reason: "the H(A) curves and the loss-factor sweep run in the full profile only (about 20 min each on this machine)"}

# ---------------------------------------------------------------- a user sweep (--config sweep=config/sweeps/NAME.yaml)
sweep_*:
  status: measured
  optional: true
  reason: "a metric of a user sweep (config/sweeps/*.yaml: any scene key, any values): what the user asked to see against the swept value; nothing to judge it against in general (the f1-amplitude sweep's points are drawn on the static equilibrium's H(A) curve, results/equilibrium/curves.png)"

# ---------------------------------------------------------------- the spinning drop (issue 14)
# results/rotating/ (pipeline.rotating), only with `--config rotating=true`: optional families
rotating_H_error_*:
  min: -0.03
  max: 0.03
  optional: true
  reason: "the settled MPS drop's H - 1 (the body's second moments: the particle centres' plus each cell's own, stretched as the start, rotating_study.body_aspect_ratio) against the theory's second-moment H - 1 at the Sigma the run settled at (paper/rotating.md sections 13, 19, 20); issue 14 asks for 3 % at Sigma <= 0.3 at a/12. With the scene's boundary pressure renormalised_free and spiral shells, measured +0.26 / +0.96 / +1.49 % at a/6, +0.35 / +0.63 / +0.96 % at a/8, +0.05 / +0.17 / +0.26 % at a/12 and +0.02 / +0.12 / +0.28 % at a/16 (Sigma0 0.1 / 0.2 / 0.3); the pair form it replaced was 10 and 20 % too round at 0.2 and 0.3. 3 % for every spacing of the study: the coarsest (a/6, +1.5 % at 0.3) is within it"
  summary: "spinning drop: the equilibrium shapes within 3 % of H - 1"
  ci:
    min: null
    max: null
    status: measured
    reason: "the reduced profile's points are a/4 and a/6 over 10 ms, shorter than the l = 2 transient's settling (six decay times are 25 ms): a smoke test of the study, not its accuracy"
rotating_L_drift_*:
  max: 0.005
  optional: true
  reason: "largest relative change of the angular momentum L_z over the run; issue 14's 0.5 %. The study's scene uses the boundary pressure renormalised_free (numerics.mps.boundary_pressure), whose gradient's net force and torque are removed on the surface particles: L is conserved to round-off (measured 0.000 % in every run)"
rotating_seconds_*:
  status: measured
  optional: true
  reason: "wall time of the point's run (2 cores shared with the other jobs): what the study's accuracy costs at each spacing; the steps are in the table"
rotating_H_order_*:
  status: measured
  optional: true
  reason: "the local order of the H - 1 error between two spacings (log of the error ratio over log of the spacing ratio; NaN where the error changes sign): how fast the shape converges from one spacing to the next. Measured (paper/rotating.md section 20): 1.45 / 1.50 from a/6 to a/8 at Sigma0 0.2 / 0.3, about 3.2 from a/8 to a/12, and from a/12 to a/16 3.2 / 1.4 / -0.2 at 0.1 / 0.2 / 0.3 (at 0.3 the error stays at 0.26-0.28 %); the fit over every spacing is rotating_H_fitted_order_*, which is gated"
rotating_lobes_rate_*:
  status: measured
  optional: true
  reason: "the growth rate of the two-lobed amplitude's envelope (least-squares slope of ln |w| from 10 ms on, when the fast wave has decayed) of a run seeded with the m = 2 shape, with the linear Ritz model's rate at the run's settled Sigma as its theory (paper/rotating.md sections 8, 17, 19): its sign is what the bracket judges; the model is a one-mode Ritz estimate, so the rate itself is reported, not banded"
rotating_lobes_below_*:
  min: 0.0
  optional: true
  reason: "the theory's bifurcation Sigma (0.3135) minus the largest settled Sigma at which the seeded lobes decay: positive when the MPS drop is stable below the bifurcation, as theory says (issue 14: the bifurcation bracketed by two Sigma that straddle it)"
  summary: "spinning drop: stable to the lobes below the bifurcation"
  ci:
    min: null
    status: measured
    reason: "the reduced profile's seeded points are a/4 over 15 ms: a smoke test of the bracket's stage, not its result"
rotating_lobes_above_*:
  min: 0.0
  optional: true
  reason: "the smallest settled Sigma at which the seeded lobes grow minus the theory's bifurcation Sigma: positive when the MPS drop turns unstable only past the bifurcation"
  summary: "spinning drop: unstable to the lobes above the bifurcation"
  ci:
    min: null
    status: measured
    reason: "as rotating_lobes_below_*: a/4, 15 ms"
rotating_lobes_width_*:
  max: 0.05
  optional: true
  reason: "the bracket's width, the unstable Sigma minus the stable one (issue 14: two Sigma values 0.05 apart); with the margins above positive it straddles the theory"
  summary: "spinning drop: the lobes' onset bracketed within 0.05"
  ci:
    max: null
    status: measured
    reason: "as rotating_lobes_below_*: a/4, 15 ms"
rotating_H_fitted_order_*:
  min: 1.0
  optional: true
  reason: "the order of the H - 1 error at one Sigma0 over all the study's spacings (least-squares slope of log |e| against log l0; NaN, and so a failure, when the error changes sign). The MPS operators at the free surface are first-order consistent, so 1 is the least the method must show (issue 14: an order of convergence at a/6, a/8, a/12). Measured on the spiral shells with the body's second moments (paper/rotating.md section 20): 3.00, 2.31, 1.93 at Sigma0 0.1, 0.2, 0.3 over a/6 ... a/16 (2.61, 2.51, 2.57 over a/6 ... a/12)"
  summary: "spinning drop: H - 1 converges at order >= 1"
  ci:
    min: null
    status: measured
    reason: "the reduced profile has two spacings (a/4, a/6) of 10 ms: no order to fit"
rotating_lobes_long_growth:
  min: 2.0
  optional: true
  reason: "the long seeded run (profile rotating.lobes.long: Sigma0 0.40, past the bifurcation) must grow its lobes: the last quarter's two-lobed amplitude over the seed's. 2: well above the seed's own adjustment (the fast wave's transient moves |w| by ~10 %), well below what the linear rate gives in 200 ms; measured 11.4 (a/8, 200 ms; paper/rotating.md section 20)"
  summary: "spinning drop: past the bifurcation the lobes grow"
  ci:
    min: null
    status: measured
    reason: "the reduced profile's long run is a/4 over 30 ms: a smoke test of the stage"
rotating_lobes_long_change:
  min: -0.02
  max: 0.02
  optional: true
  reason: "the lobes have settled: the two-lobed amplitude's mean over the run's last quarter against its third quarter. The lobed shape's own oscillations decay in ~a^2/(5 nu) = 4 ms at 50 cSt, a tenth of a quarter, so a settled shape changes by its residual ripple only (measured -0.2 % at a/8, 50-200 ms); 2 % is ten times that and a tenth of the last e-fold of the growth"
  summary: "spinning drop: the lobes' shape settles"
  ci:
    min: null
    max: null
    status: measured
    reason: "a/4 over 30 ms: the lobes are still growing"
rotating_lobes_long_amplitude:
  status: measured
  optional: true
  reason: "the settled two-lobed amplitude |w| = |I_yy - I_xx - 2i I_xy| / I_zz of the long seeded run (its last quarter's mean): the size of the lobes of the two-lobed shape the drop settled into; no theory of that branch is implemented here"
rotating_lobes_long_axis_ratio:
  status: measured
  optional: true
  reason: "the settled two-lobed shape's ratio of principal axes in the spin plane (square roots of the second moments' eigenvalues, each particle a cube of side l0), the last quarter's mean"
rotating_lobes_long_bond_end:
  status: measured
  optional: true
  reason: "Sigma at the settled spin of the long seeded run: the lobed drop's moment of inertia is larger, so at the conserved L it turns slower than it started (measured at a/8: 401 -> 295 rad/s, Sigma 0.216 at the end)"
rotating_bifurcation_bond:
  status: measured
  optional: true
  reason: "the exact two-lobed bifurcation of the axisymmetric branch (second variation of the energy at fixed Omega, equivalent-sphere radius; the brief's 0.4587 is Chandrasekhar's virial neutral point with the equatorial radius in Sigma, paper/rotating.md section 0): the theory the figure marks, tested against a shooting solver of the same eigenproblem (tests/test_rotating_drop.py)"
