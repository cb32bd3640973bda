"""Named variants of the MPS numerics, chosen by the scene key of the same name.

Each numerical choice of the scheme (the pressure gradient of eq. 8, the boundary
pressure of the surface particles, the viscosity operator, the curvature form, the
free-surface test, the initial lattice, the PPE preconditioner) is a ``Registry``:
one small function or class per variant, registered under the name the scene uses,

    pressure_gradients = Registry("numerics.mps.pressure_gradient")

    @pressure_gradients.register("standard")
    def standard(...):
        '''Article eq. (8) ...'''

and chosen by that name, ``pressure_gradients[params.pressure_gradient]``.  The
registry is the one list of the allowed names: the scene schema's enum of the key
repeats it for the error at the edge and for ``parameters.MPSParameters`` (which checks a
name without importing the compiled variants), and a test checks the two agree
(``REGISTRIES`` maps each scene key to its registry).  The pattern is Dedalus'
(``timesteppers.add_scheme``: schemes registered by a decorator and looked up by
name); composing the step from one small term per piece of physics is PySPH's
(``Equation`` classes composed into a ``Scheme`` by its flags).
"""

from __future__ import annotations

from typing import Callable, Generic, TypeVar

from ..scene import SceneError

V = TypeVar("V")

# scene key -> its registry, filled as the variant modules are imported
REGISTRIES: dict[str, "Registry"] = {}


class Registry(Generic[V]):
    """Variants of one scene key (``numerics.mps.<name>``), registered by name."""

    def __init__(self, key: str):
        if key in REGISTRIES:
            raise ValueError(f"a registry for {key} exists already")
        self.key = key
        self._variants: dict[str, V] = {}
        REGISTRIES[key] = self

    def register(self, name: str) -> Callable[[V], V]:
        """Decorator: register the function or class under ``name`` (returned unchanged)."""

        def add(variant: V) -> V:
            if name in self._variants:
                raise ValueError(f"{self.key}: {name!r} is registered twice")
            self._variants[name] = variant
            return variant

        return add

    def __getitem__(self, name: str) -> V:
        try:
            return self._variants[name]
        except KeyError:
            raise SceneError(
                self.key, f"{name!r} is not a registered variant; registered: {', '.join(self._variants)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._variants

    @property
    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._variants)
