"""The acoustic stresses on the drop surface that a scene asks for.

This is the one place where the scene's ``effects`` decide which acoustic stages
run (STUDY section 4, issue "only the effects a scene calls for"):

- ``radiation_pressure`` needs the f1 field (``levitation_field``): P_rad, eq. 2;
- ``reynolds_shear`` needs the f2 field (``rotation_field``): tau_R, eqs. 3-4.

P_rad of f2 is negligible next to that of f1 and tau_R of f1 is left out, as in the
article (STUDY section 4, Fig. 7 row).  Each drive's walls are assembled and
factorised once (``DPSMSolver``); a new drop surface only re-solves the drop part,
which is what the coupled run relies on.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import SurfacePoints
from ..scene import Scene
from ..timing import StageTimer
from .dpsm import DPSMField, DPSMSolver, scene_drop_surface, solver_for
from .stress import radiation_pressure, reynolds_shear, surface_totals


@dataclass
class SurfaceStresses:
    surface: SurfacePoints
    prad: np.ndarray  # (N,) Pa, zero where the effect is off
    tau: np.ndarray  # (N, 3) Pa, zero where the effect is off
    fields: dict = field(default_factory=dict)  # drive name -> DPSMField that was solved

    def totals(self, centre) -> dict:
        """Net force and torque (about ``centre``) of F = -P_rad n + tau_R (eq. 1)."""
        return surface_totals(
            self.surface.points, self.surface.normals, self.surface.areas, self.prad, self.tau, centre
        )


class DropAcoustics:
    """Holds one DPSM solver per drive the scene's effects need; solves for given drop surfaces."""

    def __init__(self, scene: Scene, timer: StageTimer | None = None):
        self.scene = scene
        self.timer = timer or StageTimer()
        self._solvers: dict[str, DPSMSolver] = {}
        # wall time of the expansion builds inside this object's solves (``DPSMSolver``): a
        # fixed cost of a run, like the walls', not a per-solve one
        self.expansion_build_seconds = 0.0

    @property
    def needed_drives(self) -> list[str]:
        s = self.scene
        out = []
        if s.has("levitation_field") and s.has("radiation_pressure"):
            out.append("f1")
        if s.has("rotation_field") and s.has("reynolds_shear"):
            out.append("f2")
        return out

    @property
    def solvers(self) -> dict[str, DPSMSolver]:
        """The DPSM solvers used so far, by drive name."""
        return dict(self._solvers)

    def solver(self, name: str) -> DPSMSolver:
        if name not in self._solvers:
            s = self.scene
            with self.timer.stage(f"dpsm_walls_{name}"):
                # shared, cached walls (dpsm.solver_for honours numerics.dpsm.wall_points_per_cell)
                self._solvers[name] = solver_for(s.box, s.medium, s.drive(name).frequency, s.numerics.dpsm)
        return self._solvers[name]

    def field(self, name: str, surface: SurfacePoints | None, source_offset=None) -> DPSMField:
        """The field of drive ``name`` with the rigid drop ``surface`` (None: empty box);
        ``source_offset`` scalar or one per point (default numerics.dpsm.drop_source_offset)."""
        solver = self.solver(name)
        offset = self.scene.numerics.dpsm.drop_source_offset if source_offset is None else source_offset
        before = solver.expansion_build_seconds
        with self.timer.stage(f"dpsm_drop_{name}"):
            fld = solver.solve(self.scene.drive(name), drop=surface, drop_source_offset=offset)
        self.expansion_build_seconds += solver.expansion_build_seconds - before
        return fld

    def initial_surface(self) -> SurfacePoints:
        return scene_drop_surface(self.scene)

    def stresses(
        self, surface: SurfacePoints, collocation: SurfacePoints | None = None, source_offset=None
    ) -> SurfaceStresses:
        """P_rad (f1) and tau_R (f2) at every point of ``surface``, each drive the effects ask for
        solved with the rigid drop ``collocation`` (default: ``surface`` itself; the coupled run
        passes a spread subset of its surface particles) and its sources ``source_offset``
        behind it (``field``)."""
        drop = surface if collocation is None else collocation
        n = len(surface)
        prad = np.zeros(n)
        tau = np.zeros((n, 3))
        fields = {}
        if "f1" in self.needed_drives:
            fields["f1"] = f1 = self.field("f1", drop, source_offset)
            with self.timer.stage("radiation_pressure"):
                prad = radiation_pressure(f1, surface.points)
        if "f2" in self.needed_drives:
            fields["f2"] = f2 = self.field("f2", drop, source_offset)
            with self.timer.stage("reynolds_shear"):
                # u_n != 0 between collocation points is small; kappa u_n is dropped (stress.py)
                tau = reynolds_shear(
                    f2, surface.points, surface.normals, self.scene.medium.kinematic_viscosity
                )
        return SurfaceStresses(surface, prad, tau, fields)
