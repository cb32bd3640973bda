$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  a levdrop pipeline profile (config/profiles/*.yaml): everything the profile decides.
  Numbers are YAML floats with a dot (7.0e-3; YAML 1.1 reads 7e-3 as a string, which this
  schema refuses).
type: object
additionalProperties: false
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  positives: {type: array, items: {$ref: "#/$defs/positive"}}
  sweep:
    oneOf:
      - const: article
      - type: object
        additionalProperties: false
        properties:
          knob: {type: string}
          values:
            type: array
            minItems: 1
            items: {oneOf: [{$ref: "#/$defs/positive"}, {const: article}]}
          fixed: {type: object, additionalProperties: {$ref: "#/$defs/positive"}}
          series: {type: string}
        required: [knob, values, fixed]
properties:
  coupled_runs:
    type: object
    additionalProperties: false
    properties:
      particles_per_radius: {type: number, exclusiveMinimum: 2}
      end_time: {$ref: "#/$defs/positive"}
      set: {type: object, default: {}}
    required: [particles_per_radius, end_time, set]
  radius_sweep:
    type: object
    additionalProperties: false
    properties:
      radii_mm: {type: array, items: {$ref: "#/$defs/positive"}, minItems: 1, uniqueItems: true}
      end_time: {$ref: "#/$defs/positive"}
    required: [radii_mm, end_time]
  crosscheck:
    type: object
    additionalProperties: false
    properties:
      kwave_f1_ppw: {$ref: "#/$defs/positives", minItems: 1}
      kwave_f2_ppw: {$ref: "#/$defs/positives", minItems: 1}
      kwave_f2_map_ppw: {$ref: "#/$defs/positive"}
      kwave_f2_map_cfl: {$ref: "#/$defs/positive"}
      kwave_cfl: {$ref: "#/$defs/positive"}
      kwave_3d: {type: boolean}
      kwave_3d_f1_ppw: {$ref: "#/$defs/positive"}
      kwave_3d_f2_ppw: {$ref: "#/$defs/positive"}
      eta_3d: {$ref: "#/$defs/positive"}
      dpsm_spacings: {$ref: "#/$defs/positives"}
      dpsm_f2_spacings: {$ref: "#/$defs/positives"}
    required: [kwave_f1_ppw, kwave_f2_ppw, kwave_f2_map_ppw, kwave_f2_map_cfl, kwave_cfl, kwave_3d,
               kwave_3d_f1_ppw, kwave_3d_f2_ppw, eta_3d, dpsm_spacings, dpsm_f2_spacings]
  accuracy:
    type: object
    additionalProperties: false
    properties:
      walls: {type: array, items: {$ref: "#/$defs/sweep"}, minItems: 1}
      drop: {type: array, items: {$ref: "#/$defs/sweep"}, minItems: 1}
      drop_finest:
        type: object
        additionalProperties: false
        properties:
          drop_surface_points: {type: integer, minimum: 12}
          drop_source_offset: {$ref: "#/$defs/positive"}
        required: [drop_surface_points, drop_source_offset]
      mps_ratios: {$ref: "#/$defs/positives", minItems: 1}
      mps_safety: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 1}
      mps_safety_ratio: {$ref: "#/$defs/positive"}
      # the semi-implicit surface tension at fixed time steps (s) at one spacing (optional)
      mps_semi_implicit:
        type: object
        additionalProperties: false
        required: [ratio, time_steps]
        properties:
          ratio: {$ref: "#/$defs/positive"}
          time_steps: {$ref: "#/$defs/positives", minItems: 1}
          # the same with the exact projection (numerics.mps.projection_iterations; optional)
          projected:
            type: object
            additionalProperties: false
            required: [iterations, time_steps]
            properties:
              iterations: {type: integer, minimum: 1}
              time_steps: {$ref: "#/$defs/positives", minItems: 1}
      oscillation_end_time: {$ref: "#/$defs/positive"}
      static_end_time: {$ref: "#/$defs/positive"}
      coupled_ratio: {$ref: "#/$defs/positive"}
      coupled_intervals_ms: {$ref: "#/$defs/positives", minItems: 1}
      coupled_ratios: {$ref: "#/$defs/positives", minItems: 1}
      coupled_end_time: {$ref: "#/$defs/positive"}
      mps_convergence: {type: boolean}
    required: [walls, drop, drop_finest, mps_ratios, mps_safety, mps_safety_ratio, oscillation_end_time,
               static_end_time, coupled_ratio, coupled_intervals_ms, coupled_ratios, coupled_end_time,
               mps_convergence]
  equilibrium:
    type: object
    additionalProperties: false
    properties:
      curve:
        oneOf:
          - type: "null"
          - type: object
            additionalProperties: false
            properties:
              steps: {type: integer, minimum: 1}
              step_size: {$ref: "#/$defs/positive"}
            required: [steps, step_size]
      loss_sweep:
        oneOf:
          - type: "null"
          - type: object
            additionalProperties: false
            properties:
              etas: {$ref: "#/$defs/positives", minItems: 2}
              radii_mm: {$ref: "#/$defs/positives", minItems: 1}
            required: [etas, radii_mm]
    required: [curve, loss_sweep]
  stability:
    type: object
    additionalProperties: false
    properties:
      fault_tests: {type: boolean}
    required: [fault_tests]
  # the spinning-drop study (issue 14; run with `--config rotating=true` or the target `rotating_all`)
  rotating:
    type: object
    additionalProperties: false
    properties:
      bonds:  # the starts' rotational Bond numbers Sigma0, on the axisymmetric branch
        type: array
        items: {type: number, minimum: 0, exclusiveMaximum: 0.55}
        minItems: 1
        uniqueItems: true
      ratios:  # MPS spacings a / l0
        type: array
        items: {type: number, minimum: 4}
        minItems: 1
        uniqueItems: true
      end_time: {type: number, exclusiveMinimum: 0}
      lobes:  # the two-lobed bifurcation: runs seeded with the m = 2 shape, the sign of its growth
        type: object
        additionalProperties: false
        properties:
          bonds: {type: array, items: {type: number, minimum: 0, exclusiveMaximum: 0.55}, minItems: 2, uniqueItems: true}
          ratios: {type: array, items: {type: number, minimum: 4}, minItems: 1, uniqueItems: true}
          seed: {type: number, exclusiveMinimum: 0, maximum: 0.2}  # drop.initial.deformation_m2
          end_time: {type: number, minimum: 0.015}  # the envelope is fitted from 10 ms on
          long:  # one seeded run far enough past the bifurcation, long enough for the lobes to settle
            type: object
            additionalProperties: false
            properties:
              bond: {type: number, minimum: 0, exclusiveMaximum: 0.55}
              ratio: {type: number, minimum: 4}
              end_time: {type: number, minimum: 0.02}  # its quarters judge whether it settled
            required: [bond, ratio, end_time]
        required: [bonds, ratios, seed, end_time, long]
    required: [bonds, ratios, end_time, lobes]
required: [coupled_runs, radius_sweep, crosscheck, accuracy, equilibrium, stability, rotating]
