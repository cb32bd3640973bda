"""What a snapshot must hold besides the physical state so that ``--resume`` continues bit for bit.

An MPS step keeps a few things from earlier steps to save work, each chosen so that an
uninterrupted run's numbers do not depend on it in exact arithmetic, but each fixes an
ORDER or a TOPOLOGY that the round-off follows:

* the Verlet neighbour list (``neighbours.NeighbourSearch``): the order of every particle's
  neighbours, so of every sum over them, follows the positions of its last fresh search;
* the star triangulation of the surface points (``MPSDrop.surface_element_areas``), reused
  for up to ``step.TRIANGULATION_REUSE_STEPS`` steps: the area elements follow its triangles;
* the pressure of the step before the last (``MPSDrop.pressure_previous``): the PPE's warm
  start extrapolates from it (``MPSDrop.pressure_guess``), and the solution follows the start
  within the solver's tolerance;
* with the semi-implicit surface tension, the last step's implicit increment of the surface
  pressure (``MPSDrop.capillary_increment``), where the next step's fixed point starts
  (``capillary``): its result follows the start within the fixed point's tolerance;
* in a coupled run, the DPSM expansion of the drop-wall coupling (``acoustics.dpsm``: its
  centre and ball, kept while the drop stays inside it): the tractions follow it to ~1e-10.

A resumed run that rebuilt them afresh would differ from the uninterrupted one in the last
digits after the first step (measured before this module: 1e-9 relative in the centroid
after 12 steps at a/6).  ``carried_state`` gives them as arrays for the snapshot,
``restore_carried_state`` puts them back.  The two-level PPE preconditioner is not carried:
it changes the iterates only within the solver's tolerance (numerics.mps.solver_rtol) and
is used above 2 000 interior particles only (README, "What levdrop run writes").

A cache added to the step must be added here too; tests/test_faults.py (a kill at every
named instant, then --resume, compared byte for byte with an uninterrupted run) fails if not.
"""

from __future__ import annotations

import numpy as np

from .step import MPSDrop

NEIGHBOURS = "neighbour_reference"
TRIANGLES = ("triangulation_surface", "triangulation_step", "triangulation_triangles")
PREVIOUS_PRESSURE = "pressure_previous"
CAPILLARY_INCREMENT = "capillary_increment"


def _providers(tractions) -> list:
    """The traction providers inside ``tractions`` (a HeldTractions, a SumOfTractions, one)."""
    tractions = getattr(tractions, "provider", tractions)
    return [p for p in getattr(tractions, "providers", [tractions]) if p is not None]


def carried_state(drop: MPSDrop, tractions=None) -> dict[str, np.ndarray]:
    """The arrays a snapshot carries for an exact resume (module docstring), with those of the
    traction providers that have any (``carried_state()``: the coupled run's DPSM expansion)."""
    out: dict[str, np.ndarray] = {}
    for provider in _providers(tractions):
        if hasattr(provider, "carried_state"):
            out.update(provider.carried_state())
    reference = getattr(drop.neighbour_search, "reference_positions", None)
    if reference is not None:
        out[NEIGHBOURS] = reference
    cache = drop._triangulation  # (surface index, step of the triangulation, triangles)
    if cache is not None:
        out.update(zip(TRIANGLES, (np.asarray(cache[0]), np.int64(cache[1]), np.asarray(cache[2]))))
    if drop.pressure_previous is not None:
        out[PREVIOUS_PRESSURE] = drop.pressure_previous
    if drop.capillary_increment is not None:
        out[CAPILLARY_INCREMENT] = drop.capillary_increment
    return out


def restore_carried_state(drop: MPSDrop, arrays, tractions=None) -> None:
    """Put back what ``carried_state`` saved (absent keys: nothing was carried)."""
    for provider in _providers(tractions):
        if hasattr(provider, "restore_carried_state"):
            provider.restore_carried_state(arrays)
    if NEIGHBOURS in arrays and hasattr(drop.neighbour_search, "restore"):
        drop.neighbour_search.restore(arrays[NEIGHBOURS], drop.p.influence_radius)
    if all(k in arrays for k in TRIANGLES):
        surface, step, triangles = (arrays[k] for k in TRIANGLES)
        drop._triangulation = (np.array(surface, copy=True), int(step), np.array(triangles, copy=True))
    if PREVIOUS_PRESSURE in arrays:
        drop.pressure_previous = np.array(arrays[PREVIOUS_PRESSURE], dtype=np.float64, copy=True)
    if CAPILLARY_INCREMENT in arrays:
        drop.capillary_increment = np.array(arrays[CAPILLARY_INCREMENT], dtype=np.float64, copy=True)
