# JSON Schema (draft 2020-12) of a levdrop scene. SI units throughout.
# Defaults live here and only here: levdrop.scene fills them in before validation.
# Every key is documented in README.md ("The scene format").
$schema: "https://json-schema.org/draft/2020-12/schema"
title: levdrop scene
type: object
additionalProperties: false
required: [name, box, medium, drop, drives, effects]
properties:
  name: {type: string, minLength: 1}
  description: {type: string, default: ""}
  box:
    type: object
    additionalProperties: false
    required: [size]
    properties:
      # edge lengths (m) of the closed rectangular box, centred on the origin
      size: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 3, maxItems: 3}
  medium:
    type: object
    additionalProperties: false
    required: [density, sound_speed]
    properties:
      density: {type: number, exclusiveMinimum: 0}              # kg/m^3
      sound_speed: {type: number, exclusiveMinimum: 0}          # m/s
      kinematic_viscosity: {type: number, minimum: 0, default: 15.1e-6}  # m^2/s
      # dimensionless loss: k = (omega/c) (1 - j loss_factor)  (STUDY section 6)
      loss_factor: {type: number, minimum: 0, maximum: 0.1, default: 1.0e-3}
  drop:
    type: object
    additionalProperties: false
    required: [radius, centre, material]
    properties:
      radius: {type: number, exclusiveMinimum: 0}               # m
      centre: {type: array, items: {type: number}, minItems: 3, maxItems: 3}  # m
      model: {enum: [fluid, rigid], default: fluid}
      material:
        type: object
        additionalProperties: false
        required: [density, surface_tension, kinematic_viscosity]
        properties:
          density: {type: number, exclusiveMinimum: 0}          # kg/m^3
          sound_speed: {type: number, exclusiveMinimum: 0, default: 1900.0}  # m/s
          surface_tension: {type: number, minimum: 0}           # N/m
          kinematic_viscosity: {type: number, minimum: 0}       # m^2/s
      initial:
        type: object
        additionalProperties: false
        default: {}
        properties:
          # relative amplitude eps of an l=2 shape r = a (1 + eps P2(cos theta)), volume kept
          deformation_l2: {type: number, minimum: -0.5, maximum: 0.5, default: 0.0}
          # a two-lobed (l = 2, m = 2) seed e: (x, y, z) -> (x (1 + e), y / (1 + e), z) after the
          # lattice and its l2 shape, volume kept exactly; r = a (1 + e sin^2(theta) cos(2 phi)) to
          # first order in e (fluid/lattice.py initial_particles)
          deformation_m2: {type: number, minimum: -0.3, maximum: 0.3, default: 0.0}
          spin: {type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}      # rad/s
          velocity: {type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}  # m/s
  drives:
    type: object
    # drive name -> drive; the article's are f1 (levitation) and f2 (rotation)
    additionalProperties:
      type: object
      additionalProperties: false
      required: [frequency, faces]
      properties:
        frequency: {type: number, exclusiveMinimum: 0}          # Hz
        faces:
          type: array
          minItems: 1
          items:
            type: object
            additionalProperties: false
            required: [face, amplitude]
            properties:
              face: {enum: ["x-", "x+", "y-", "y+", "z-", "z+"]}
              # target pressure amplitude (Pa) of the mode this face drives alone in the
              # empty box (README, "How a drive is scaled"; acoustics/field.py)
              amplitude: {type: number, exclusiveMinimum: 0}
              phase_deg: {type: number, default: 0.0}           # degrees
  effects:
    type: array
    uniqueItems: true
    items:
      enum:
        - levitation_field     # solve the f1 field
        - rotation_field       # solve the f2 field
        - radiation_pressure   # P_rad of f1 on the drop (eq. 2)
        - reynolds_shear       # tau_R of f2 on the drop (eqs. 3-4)
        - surface_tension
        - viscosity
        - gravity
        - air_drag
        - prescribed_traction  # tractions given in `tractions` (validation scenes)
  gravity: {type: number, minimum: 0, default: 9.8}             # m/s^2, along -z
  air_drag:
    type: object
    additionalProperties: false
    default: {}
    properties:
      # stokes: 6 pi eta0 a U and 8 pi eta0 a^3 Omega; article: coefficient * velocity
      model: {enum: [stokes, article], default: stokes}
      coefficient: {type: number, minimum: 0, default: 0.001}   # 1/s (article, unit unclear)
  tractions:
    type: object
    additionalProperties: false
    default: {}
    properties:
      pressure: {type: number, default: 0.0}                    # Pa, uniform normal pressure
      azimuthal_shear: {type: number, default: 0.0}             # Pa, tau0 of tau0 sin(theta) e_phi
  numerics:
    type: object
    additionalProperties: false
    default: {}
    properties:
      dpsm:
        type: object
        additionalProperties: false
        default: {}
        properties:
          wall_source_spacing: {type: number, exclusiveMinimum: 0, default: 4.0e-3}    # m
          # article: 3.15 mm (lambda1/6); 4.5 mm halves the error at 4 mm spacing (README)
          wall_source_offset: {type: number, exclusiveMinimum: 0, default: 4.5e-3}     # m
          # wall condition = mean normal velocity over q x q sub-points of each cell (1: point collocation)
          wall_points_per_cell: {type: integer, minimum: 1, maximum: 4, default: 2}
          # behind the drop surface; null -> 1.5 mean point spacings (README; the article's a/12 is too close)
          drop_source_offset: {type: [number, "null"], exclusiveMinimum: 0, default: null}  # m
          # DPSM collocation points on the drop (the initial sphere; a subset of the MPS surface particles later)
          drop_surface_points: {type: integer, minimum: 12, default: 288}
      mps:
        type: object
        additionalProperties: false
        default: {}
        properties:
          # initial lattice spacing; null -> radius/12 (STUDY section 6)
          particle_spacing: {type: [number, "null"], exclusiveMinimum: 0, default: null}  # m
          influence_radius_ratio: {type: number, exclusiveMinimum: 1, default: 2.1}      # r_e / l0
          # MPS step; null -> chosen from the stability limits
          time_step: {type: [number, "null"], exclusiveMinimum: 0, default: null}        # s
          safety_factor: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5}
          # initial particles: shells of iso-latitude rings (smooth surface, mirror
          # symmetric: an axisymmetric load gives no torque), concentric golden-spiral
          # shells (smooth; chiral about z: spurious spin under an axisymmetric load with
          # the plain difference-form boundary pressure), or the simple cubic lattice of
          # standard MPS (staircase surface); fluid/lattice.py, paper/mps.md
          lattice: {enum: [ring_shells, spherical_shells, cubic], default: ring_shells}
          # pressure gradient: article eq. (8) with P_hat = min (standard), plain
          # difference form, or pairwise antisymmetric sum form (conservative)
          pressure_gradient: {enum: [conservative, standard, difference], default: conservative}
          # viscosity: central pair forces (conserve angular momentum) or the MPS Laplacian
          viscosity_operator: {enum: [central, standard], default: central}
          # free-surface detection: cone test or number density d < surface_threshold d0
          surface_detection: {enum: [cone, number_density], default: cone}
          surface_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.8}
          # curvature fit window radius / l0
          curvature_radius_ratio: {type: number, minimum: 1.5, maximum: 6, default: 2.5}
          # gamma of the number-density term of the pressure Poisson source (0: divergence only)
          density_correction: {type: number, minimum: 0, maximum: 0.5, default: 0.01}
          # add 2 mu du_n/dn to the Dirichlet pressure (p = P_rad + sigma kappa + 2 mu du_n/dn).
          # Off by default: against the exact viscous l = 2 mode (validation.viscous_mode.viscous_drop_mode)
          # the l = 2 errors then fall with the spacing (a/12: period +0.4 %, decay +6.4 %, orders
          # 2.1 / 1.35), while with it on they level off at +2.8 % / -9.6 % (the one-sided viscous
          # sum of the surface particles already carries the viscous surface stress; paper/mps.md)
          viscous_normal_stress: {type: boolean, default: false}
          # mean curvature of the surface particles: Laplacian (kernel) form, positive
          # response at every wavelength, or the least-squares height fit's own (which
          # amplifies short ripples: unstable under sustained shear); fluid/curvature.py
          curvature_form: {enum: [kernel, fit], default: kernel}
          # the surface particles' boundary pressure term: along the fitted normal with the
          # true surface area (a pressure P = G z pushes with -G V), along the normal only,
          # or along the deficiency vector (the plain difference form: 0.9 of the force)
          # normal_area_torque_free: normal_area with the boundary term's net torque removed, for a
          # free drop (no radiation or prescribed pressure): a lobed spinning drop then keeps its L
          # renormalised_free: for a free drop (no gravity, radiation or prescribed pressure): the
          # renormalised gradient (exact for a linear pressure, surface included) at every particle,
          # its net force and torque removed, with the Dirichlet pressure moved to the particle
          # centres and the surface at each surface particle's layer half thickness (fluid/terms.py,
          # fluid/step.py; paper/rotating.md section 19): a spinning drop's equilibrium within 0.14 % of H - 1 at a/12
          boundary_pressure: {enum: [normal_area, normal_area_torque_free, normal, deficiency, renormalised_free], default: normal_area}
          # relative residual of the conjugate-gradient pressure solve (1e-6: errors of 2e-5 of the
          # l = 2 mode's pressure swing at a/12; fluid/parameters.py)
          solver_rtol: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3, default: 1.0e-6}
          # preconditioner of that solve: Jacobi plus a coarse correction on 4 l0 aggregates
          # (iterations flat in N; plain Jacobi below 2 000 interior particles) or plain Jacobi
          # (iterations grow like N^(1/3)); both stop at the relative residual solver_rtol; fluid/ppe.py
          ppe_preconditioner: {enum: [two_level, jacobi], default: two_level}
          # how sigma kappa enters the PPE: the curvature of the step's start positions
          # (explicit, the article's; capillary limit on the step), or with the linearised
          # increment of the positions the step moves to (semi_implicit: no capillary limit,
          # the viscous term a Runge-Kutta-Legendre super-step; the step is set by the
          # advective limit and the coupling interval); fluid/capillary.py, paper/mps.md section 6
          surface_tension_scheme: {enum: [explicit, semi_implicit], default: explicit}
          # iterations of flexible GMRES that refine the pressure of the PPE (an approximate
          # projection: the MPS Laplacian is not the divergence of the pressure gradient) to the
          # exact projection D G P = source; 0: the article's PPE alone, whose left-over divergence
          # the next step removes, a step late (the l = 2 damping then falls in proportion to the
          # step: +13.9 % decay error at 0.2 ms against +6.6 % at 20 us, a/12). 4: +4.3 % at
          # 0.2 ms, for ~2x the step's cost; fluid/projection.py, paper/mps.md section 6
          projection_iterations: {type: integer, minimum: 0, maximum: 50, default: 0}
          # Verlet skin of the neighbour list, as a fraction of the influence radius: the list
          # is kept at r_e (1 + skin) and searched afresh only when particles have moved
          # relative to each other by more than the skin allows (the same neighbours, exactly);
          # null: a fresh search every step; fluid/neighbours.py
          neighbour_skin: {type: [number, "null"], minimum: 0, default: 0.1}
      coupling_interval: {type: number, exclusiveMinimum: 0, default: 2.0e-4}   # s (article "dt")
      # where DPSM sees the drop at each coupling: held (the article's: the drop at the interval's
      # start, its tractions held over the interval; a lag of half an interval, which pumps the
      # drop's vertical swing in the trap at ~omega^2 interval / 2, measurable over seconds) or
      # midpoint (the surface moved on by half an interval with its velocity: no first-order lag);
      # fluid/run.py, paper/rotating.md section 17
      coupling_scheme: {enum: [held, midpoint], default: held}
      # > 0: a run of zero duration computes nothing (and would look complete)
      end_time: {type: number, exclusiveMinimum: 0, default: 0.05}             # s
      snapshot_interval: {type: number, exclusiveMinimum: 0, default: 5.0e-3}  # s
      # a run stops (last good state saved) when the drop flattens beyond this aspect ratio:
      # a sheet a few particles thick is close to break-up and beyond what MPS resolves
      max_aspect_ratio: {type: number, exclusiveMinimum: 1, default: 3.0}
