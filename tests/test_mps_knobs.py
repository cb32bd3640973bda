"""One name per knob (issue 13): the scene's keys, MPSParameters' fields and the registries of
named variants agree, and a named variant reaches the step.

The registries (``fluid.registry``) are the one list of the allowed variant names; the
schema's enums repeat them for the error at the edge, so the two are checked equal here.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from levdrop.fluid import run
from levdrop.fluid.lattice import initial_particles
from levdrop.fluid.neighbours import NeighbourSearch, neighbour_list
from levdrop.fluid.parameters import MPSParameters, stability_limits
from levdrop.fluid.ppe import JacobiPreconditioner, PPEPreconditioner
from levdrop.fluid.registry import REGISTRIES
from levdrop.fluid.step import MPSDrop
from levdrop.scene import Material, MPSNumerics, SceneError, load_scene, schema

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "mps_l2_oscillation.yaml"
A = 1.0e-3
STAGES = ["neighbours", "surface", "curvature", "explicit", "ppe", "correction"]


def glycerol(l0: float, **knobs) -> MPSParameters:
    """The article's glycerol at spacing l0 with the given MPS knobs."""
    return MPSParameters(
        density=1260.0, surface_tension=0.0634, kinematic_viscosity=2e-5, particle_spacing=l0, **knobs
    )


def mps_schema() -> dict:
    return schema()["properties"]["numerics"]["properties"]["mps"]["properties"]


def test_every_enum_key_is_a_registry_with_the_same_names():
    props = mps_schema()
    assert set(REGISTRIES) == {f"numerics.mps.{k}" for k, v in props.items() if "enum" in v}
    for key, registry in REGISTRIES.items():
        entry = props[key.rsplit(".", 1)[1]]
        assert set(registry.names) == set(entry["enum"]), key
        assert entry["default"] in registry, key


def test_unknown_variant_is_one_line_naming_the_key_and_the_registered_names():
    with pytest.raises(SceneError) as err:
        MPSParameters(
            density=1260.0,
            surface_tension=0.06,
            kinematic_viscosity=2e-5,
            particle_spacing=A / 6,
            pressure_gradient="eq8",
        )
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("numerics.mps.pressure_gradient: 'eq8'"), msg
    assert all(name in msg for name in ("conservative", "standard", "difference")), msg
    with pytest.raises(SceneError, match=r"^numerics\.mps\.lattice: 'hexagonal'.*ring_shells"):
        initial_particles((0, 0, 0), A, A / 6, lattice="hexagonal")


def test_parameters_carry_the_scene_keys_of_the_same_name():
    scene = load_scene(
        SCENE,
        {
            "numerics.mps.particle_spacing": A / 6,
            "numerics.mps.neighbour_skin": None,
            "numerics.mps.ppe_preconditioner": "jacobi",
            "numerics.mps.pressure_gradient": "difference",
            "numerics.mps.solver_rtol": 1e-9,
        },
    )
    p = run.parameters_from_scene(scene)
    from_scene = {f.name for block in (Material, MPSNumerics) for f in dataclasses.fields(block)}
    named = {f.name for f in dataclasses.fields(MPSParameters)} - set(run.FROM_EFFECTS)
    assert named - from_scene == {"solver_maxiter"}  # the one field no scene key sets
    for name in named & from_scene:
        block = scene.drop.material if hasattr(scene.drop.material, name) else scene.numerics.mps
        assert getattr(p, name) == getattr(block, name), name
    assert (p.neighbour_skin, p.ppe_preconditioner, p.pressure_gradient, p.solver_rtol) == (
        None,
        "jacobi",
        "difference",
        1e-9,
    )
    drop = run.initial_drop(scene, p)
    assert drop.neighbour_search is neighbour_list and isinstance(drop.preconditioner, JacobiPreconditioner)
    default = run.initial_drop(load_scene(SCENE, {"numerics.mps.particle_spacing": A / 6}))
    assert isinstance(default.neighbour_search, NeighbourSearch) and default.neighbour_search.skin == 0.1
    assert isinstance(default.preconditioner, PPEPreconditioner)


@pytest.mark.parametrize("surface_tension_on", [True, False])
def test_step_records_its_stages_in_the_drop_timer(surface_tension_on):
    """The stage names reach metrics.json as mps_<name>; the curvature runs only with surface tension."""
    p = MPSParameters(
        density=1260.0,
        surface_tension=63.4e-3,
        kinematic_viscosity=20e-6,
        particle_spacing=A / 6,
        surface_tension_on=surface_tension_on,
    )
    x, u = initial_particles((0, 0, 0), A, p.particle_spacing, lattice="ring_shells", deformation_l2=0.05)
    drop = MPSDrop(p, x, u)
    drop.geometry()  # the geometry the first step reuses: timed once, as that step's
    dt = 0.5 * min(stability_limits(p, 0.0).values())
    for _ in range(2):
        drop.step(dt)
    want = STAGES if surface_tension_on else [s for s in STAGES if s != "curvature"]
    assert drop.timer.stages == want
    assert all(drop.timer.calls[s] == 2 for s in want)
    assert np.all(np.isfinite(drop.x))


def test_torque_free_boundary_removes_the_surface_pressures_torque_and_nothing_else():
    """boundary_pressure = normal_area_torque_free (fluid/terms.py): on a two-lobed drop under a
    non-axisymmetric pressure the normal_area boundary term torques the drop; the variant's
    torque is zero to round-off, its net force is the same, and it changes only the surface
    particles' gradient, by a rigid rotation field about their centroid (alpha x (r - r_s))."""
    from levdrop.fluid.terms import pressure_gradients

    a, l0 = 1.0e-3, 1.0e-3 / 6
    x, u = initial_particles((0, 0, 0), a, l0, lattice="ring_shells", deformation_l2=-0.2, deformation_m2=0.1)
    r = x - x.mean(axis=0)
    # a pressure with an m = 1 twist about z (sin(phi) varying with z): a torque about every axis
    pressure = 100.0 + 4.0e4 * r[:, 0] * r[:, 2] / a + 3.0e7 * r[:, 0] * r[:, 1]
    grads = {}
    for name in ("normal_area", "normal_area_torque_free"):
        drop = MPSDrop(glycerol(l0, boundary_pressure=name), x, u)
        geo = drop.geometry()
        grads[name] = pressure_gradients["conservative"](drop, geo, pressure, None)
    plain, free = grads["normal_area"], grads["normal_area_torque_free"]
    scale = np.abs(np.cross(r, plain)).sum()
    assert np.linalg.norm(np.cross(r, plain).sum(axis=0)) > 1e-3 * scale  # the lattice's torque
    assert np.linalg.norm(np.cross(r, free).sum(axis=0)) < 1e-12 * scale
    change = free - plain
    inner = ~geo.surface
    assert np.all(change[inner] == 0.0)
    assert np.linalg.norm(change.sum(axis=0)) < 1e-12 * np.abs(plain).sum()  # the net force is kept
    # a rigid rotation field about the surface centroid: orthogonal to r - r_s
    rs = r[geo.surface_index] - r[geo.surface_index].mean(axis=0)
    assert (
        np.abs(np.einsum("ij,ij->i", change[geo.surface_index], rs)).max() < 1e-9 * np.abs(change).max() * a
    )


def test_torque_free_boundary_is_refused_with_an_external_pressure():
    raw_scene = Path(__file__).resolve().parents[1] / "data" / "scenes" / "article_a1p0.yaml"
    with pytest.raises(SceneError, match="^numerics.mps.boundary_pressure"):
        load_scene(raw_scene, {"numerics.mps.boundary_pressure": "normal_area_torque_free"})


def test_renormalised_free_gradient_is_exact_for_a_linear_pressure_and_exerts_no_net_force_or_torque():
    """boundary_pressure = renormalised_free (fluid/terms.py): the renormalised gradient is exact
    for a linear pressure at every particle, the one-sided surface ones included (where the pair
    form sees about half of the normal gradient); on a pressure with a twist the net force and
    torque of the gradient are removed to round-off by a shift and a rigid rotation field of the
    surface particles' rows only."""
    from levdrop.fluid import operators as ops
    from levdrop.fluid.terms import pressure_gradients

    a, l0 = 1.0e-3, 1.0e-3 / 6
    x, u = initial_particles((0, 0, 0), a, l0, lattice="ring_shells", deformation_l2=-0.2)
    drop = MPSDrop(glycerol(l0, boundary_pressure="renormalised_free"), x, u)
    geo = drop.geometry()
    nb = geo.neighbours
    G = np.array([3.0e4, -1.0e4, 2.0e4])  # Pa/m
    rows = np.arange(drop.n, dtype=np.int64)
    g = ops.pressure_gradient_renormalised_rows(drop.x, 50.0 + x @ G, rows, nb.ptr, nb.idx, geo.pair_weights)
    assert np.abs(g - G).max() < 1e-9 * np.abs(G).max()
    pair = pressure_gradients["conservative"](
        MPSDrop(glycerol(l0, boundary_pressure="normal"), x, u), geo, 50.0 + x @ G, None
    )
    sidx = geo.surface_index
    assert np.abs(pair[sidx] - G).max() > 0.3 * np.abs(G).max()  # the pair form's one-sided surface rows
    r = x - x.mean(axis=0)
    pressure = 100.0 + 4.0e4 * r[:, 0] * r[:, 2] / a + 3.0e7 * r[:, 0] * r[:, 1] + x @ G
    raw = ops.pressure_gradient_renormalised_rows(drop.x, pressure, rows, nb.ptr, nb.idx, geo.pair_weights)
    free = pressure_gradients["conservative"](drop, geo, pressure, None)
    scale = np.abs(raw).sum()
    assert np.linalg.norm(free.sum(axis=0)) < 1e-12 * scale
    assert np.linalg.norm(np.cross(r, free).sum(axis=0)) < 1e-12 * scale * a
    assert np.all(free[~geo.surface] == raw[~geo.surface])


def test_renormalised_free_surface_sits_at_the_layers_half_thickness():
    """The surface of renormalised_free (``MPSDrop._surface_offset_geometry``) is l0/2 outside the
    outer shell of the undeformed drop, within a few percent of l0, and on the spheroid start of a
    spinning drop further out at the equator than at the poles (the stretched outer layer), so
    that the body the surface points enclose has the particles' second-moment aspect ratio."""
    a, l0 = 1.0e-3, 1.0e-3 / 8
    for eps, check in ((0.0, "round"), (-0.12, "oblate")):
        x, u = initial_particles((0, 0, 0), a, l0, lattice="ring_shells", deformation_l2=eps)
        offsets = {}
        for name in ("normal_area", "renormalised_free"):
            drop = MPSDrop(glycerol(l0, boundary_pressure=name), x, u)
            geo = drop.geometry()
            s = geo.surface_index
            offsets[name] = (
                np.einsum("ij,ij->i", geo.surface_points - x[s], geo.normals),
                np.abs(geo.normals[:, 2]),
            )
        h, nz = offsets["renormalised_free"]
        assert np.allclose(offsets["normal_area"][0], 0.5 * l0, rtol=1e-3, atol=0.0)
        if check == "round":
            assert abs(h.mean() / l0 - 0.5) < 0.03 and h.std() < 0.03 * l0
        else:
            assert h[nz < 0.2].mean() > 0.51 * l0 and h[nz > 0.95].mean() < 0.46 * l0


def test_renormalised_free_is_refused_with_gravity_or_an_external_pressure():
    scenes = Path(__file__).resolve().parents[1] / "data" / "scenes"
    for name in ("article_a1p0.yaml", "mps_free_fall.yaml"):
        with pytest.raises(SceneError, match="^numerics.mps.boundary_pressure"):
            load_scene(scenes / name, {"numerics.mps.boundary_pressure": "renormalised_free"})
