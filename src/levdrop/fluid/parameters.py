"""The MPS step's parameters from a scene, and the time step they allow.

Everything here is plain arithmetic on the scene: no compiled kernel and no solver is
imported, so ``levdrop validate``, the work limits (``levdrop.limits``) and a refusal of
``levdrop run`` cost what the scene's validation costs (0.3 s), not the ~1 s of importing
the step (numba, scipy.sparse, scipy.spatial).  ``step`` and ``run`` use these names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import lru_cache

from ..scene import Scene, SceneError, schema


@lru_cache(maxsize=1)
def _variant_names() -> dict[str, tuple[str, ...]]:
    """numerics.mps field -> its variants' names, for the fields that name a variant."""
    props = schema()["properties"]["numerics"]["properties"]["mps"]["properties"]
    return {name: tuple(entry["enum"]) for name, entry in props.items() if "enum" in entry}


@dataclass(frozen=True)
class MPSParameters:
    """Everything the MPS step needs, in SI units.

    A field named like a scene key holds that key's value (``drop.material.*`` and
    ``numerics.mps.*``; ``parameters_from_scene`` copies them by name, and the
    schema documents each); the last four follow the scene's ``effects``.  A named
    variant must be registered (``registry``): an unknown one is refused here, with
    the registered names.
    """

    density: float  # rho_L, kg/m^3
    surface_tension: float  # sigma, N/m
    kinematic_viscosity: float  # nu, m^2/s
    particle_spacing: float  # l0, m
    influence_radius_ratio: float = 2.1  # r_e / l0
    pressure_gradient: str = "conservative"  # terms.pressure_gradients
    # the conservative gradient's boundary term on the surface particles: terms.boundary_pressures
    boundary_pressure: str = "normal_area"
    viscosity_operator: str = "central"  # terms.viscosity_operators
    surface_detection: str = "cone"  # surface.surface_detections
    surface_threshold: float = 0.8  # d < threshold d0 (number_density)
    curvature_form: str = "kernel"  # curvature.curvature_forms
    curvature_radius_ratio: float = 2.5  # fit window / l0
    density_correction: float = 0.01  # gamma of the PPE source
    # add the viscous normal stress 2 mu e_nn to the Dirichlet pressure (the normal-stress
    # condition p = p_ext + sigma kappa + 2 mu du_n/dn of a free surface); off: see the schema
    viscous_normal_stress: bool = False
    ppe_preconditioner: str = "two_level"  # ppe.ppe_preconditioners
    # how sigma kappa enters the PPE: capillary.surface_tension_schemes (explicit: the article's)
    surface_tension_scheme: str = "explicit"
    # FGMRES iterations refining eq. (11)'s approximate projection to the exact one, D G P = s
    # (``projection``); 0: the article's approximate projection, whose left-over divergence
    # the next step removes, a lag that lowers the damping in proportion to the step
    projection_iterations: int = 0
    # CG relative residual |b - A P| <= rtol |b|.  1e-6: warm started from the extrapolated
    # pressure (``step.MPSDrop.pressure_guess``) CG then takes 4-5 iterations a step at a/12
    # instead of 13 at 1e-8, and the step's outcome moves by far less than anything the study
    # measures.  Against a solve to 1e-13 (``benchmarks/bench_ppe_tolerance.py``: one step of
    # the l = 2 drop at a/12, eps = 0.05): pressure error max 3.1e-4 Pa (2.4e-5 of the mode's
    # 12.7 Pa pressure swing, 2e-6 of the Laplace pressure), velocity error 2.0e-6 of the
    # largest speed, removed by the next step's projection (a gradient of dP = 0 on the
    # surface); at 1e-5 CG stops at the guess itself (0 iterations), so 1e-6 is the loosest
    # that still solves.  The l = 2 drop's fitted period and decay (30 ms, a/12) agree with
    # 1e-8 to all printed digits (paper/mps.md section 6; ``tests/test_mps_neighbours.py``)
    solver_rtol: float = 1e-6
    solver_maxiter: int = 2000  # CG iterations before the step gives up (not a scene key)
    # Verlet skin as a fraction of r_e (``neighbours.NeighbourSearch``); None: a fresh search every step
    neighbour_skin: float | None = 0.1
    # from scene.effects
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m/s^2 (zero when the effect is off)
    surface_tension_on: bool = True
    viscosity_on: bool = True
    # air drag (STUDY section 6): None, ("stokes", eta0) or ("article", coefficient 1/s)
    air_drag: tuple[str, float] | None = None

    def __post_init__(self):
        # a field with an enum in the scene schema names a variant (``registry``): an unknown
        # name raises the one-line SceneError naming the key and the variants.  The schema's
        # enum is the registries' list (tests/test_mps_knobs.py checks the two agree), read
        # here so that building the parameters, as ``levdrop validate`` and the work limits
        # do, imports none of the compiled step
        for f in fields(self):
            allowed = _variant_names().get(f.name)
            if allowed is not None and getattr(self, f.name) not in allowed:
                value = getattr(self, f.name)
                raise SceneError(
                    f"numerics.mps.{f.name}",
                    f"{value!r} is not a registered variant; registered: {', '.join(allowed)}",
                )

        if self.projection_iterations and self.pressure_gradient == "standard":
            raise SceneError(
                "numerics.mps.projection_iterations",
                f"{self.projection_iterations} needs a pressure gradient linear in P (conservative or "
                "difference); the standard gradient takes min(P_i, P_j) pair by pair (use 0)",
            )

    @property
    def influence_radius(self) -> float:
        return self.influence_radius_ratio * self.particle_spacing

    @property
    def mass(self) -> float:
        return self.density * self.particle_spacing**3


def stability_limits(p: MPSParameters, umax: float) -> dict[str, float]:
    """Explicit-step limits (STUDY section 5): advective CFL 0.2 l0/u, viscous 0.2 l0^2/nu,
    capillary sqrt(rho l0^3 / (2 pi sigma)).  A missing physics gives +inf."""
    l0 = p.particle_spacing
    # the semi-implicit surface tension has no capillary limit and integrates the viscous term
    # by a super-step (``capillary``): only the advective limit (and the coupling interval)
    # sets its step
    semi = p.surface_tension_scheme == "semi_implicit"
    viscous = p.viscosity_on and p.kinematic_viscosity > 0 and not semi
    capillary = p.surface_tension_on and p.surface_tension > 0 and not semi
    return {
        "advective": 0.2 * l0 / umax if umax > 0 else math.inf,
        "viscous": 0.2 * l0 * l0 / p.kinematic_viscosity if viscous else math.inf,
        "capillary": (
            math.sqrt(p.density * l0**3 / (2 * math.pi * p.surface_tension)) if capillary else math.inf
        ),
    }


# the MPSParameters fields that are not scene keys of the same name: set from scene.effects
# (gravity, the physics switches, the air-drag model) or left at their default (solver_maxiter)
FROM_EFFECTS = ("gravity", "surface_tension_on", "viscosity_on", "air_drag")


def parameters_from_scene(scene: Scene) -> MPSParameters:
    """MPS parameters: drop.material.* and numerics.mps.* copied by name into the fields of the
    same name; physics the scene does not list (scene.effects) is switched off."""
    wanted = {f.name for f in fields(MPSParameters)} - set(FROM_EFFECTS)
    same_name = {
        f.name: getattr(block, f.name)
        for block in (scene.drop.material, scene.numerics.mps)
        for f in fields(block)
        if f.name in wanted
    }
    drag = None
    if scene.has("air_drag"):
        if scene.air_drag.model == "stokes":
            drag = ("stokes", scene.medium.dynamic_viscosity)
        else:
            drag = ("article", scene.air_drag.coefficient)
    return MPSParameters(
        **same_name,
        gravity=(0.0, 0.0, -scene.gravity) if scene.has("gravity") else (0.0, 0.0, 0.0),
        surface_tension_on=scene.has("surface_tension"),
        viscosity_on=scene.has("viscosity"),
        air_drag=drag,
    )


def choose_substeps(scene: Scene, params: MPSParameters, umax: float) -> tuple[int, float, str, dict]:
    """(number of sub-steps per coupling interval, dt, limiting criterion, all limits)."""
    lim = stability_limits(params, umax)
    which = min(lim, key=lim.get)
    stable = scene.numerics.mps.safety_factor * lim[which]
    interval = scene.numerics.coupling_interval
    asked = scene.numerics.mps.time_step
    if asked is not None:
        if asked > lim[which]:
            raise SceneError(
                "numerics.mps.time_step",
                f"{asked:g} s exceeds the {which} stability limit {lim[which]:.3g} s at this "
                f"spacing; use null (chosen from the limits) or a step <= {stable:.3g} s",
            )
        stable = min(stable, asked)
    if not math.isfinite(stable):
        stable = interval
    n = max(1, math.ceil(interval / stable - 1e-9))
    return n, interval / n, which, lim


def check_runnable(scene: Scene) -> None:
    """A scene whose drop does not move has nothing to integrate in time."""
    if scene.drop.model != "fluid":
        raise SceneError(
            "drop.model",
            f"{scene.drop.model!r}: a rigid drop has no time integration (no "
            "MPS); use `levdrop forces` for its surface stresses, or model: fluid "
            "to run it",
        )
