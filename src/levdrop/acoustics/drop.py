"""The acoustic stresses on the drop surface that a scene asks for.

This is the one place where the scene's ``effects`` decide which acoustic stages
run (STUDY section 4, issue "only the effects a scene calls for"):

- ``radiation_pressure`` needs the f1 field (``levitation_field``): P_rad, eq. 2;
- ``reynolds_shear`` needs the f2 field (``rotation_field``): tau_R, eqs. 3-4.

P_rad of f2 is negligible next to that of f1 and tau_R of f1 is left out, as in the
article (STUDY section 4, Fig. 7 row).  Each drive's walls are assembled and
factorised once (``DPSMSolver``); a new drop surface only re-solves the drop part,
which is what the coupled run relies on.  When both drives are needed and numba has two
threads, their re-solves run side by side, f2's on a second thread (``fields``): each is dense
work on its own thread's BLAS, so the bits are those of one after the other, in ~0.55x the
time (measured at a = 1 mm, 288 collocation points: 28-31 ms for the two in turn, 16-17 ms
side by side; 13-14 ms for one).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numba
import numpy as np

from ..geometry import SurfacePoints
from ..scene import Scene
from ..threads import serial_blas
from ..timing import StageTimer
from .dpsm import DPSMField, DPSMSolver, scene_drop_surface, solver_for
from .stress import radiation_pressure, reynolds_shear, surface_totals

# the stage of a drive's drop re-solve is DROP_STAGE + its name; two drives re-solved side by
# side share one stage, DROP_STAGE + "f1+f2" (``DropAcoustics.fields``)
DROP_STAGE = "dpsm_drop_"


def drop_solve_calls(stages) -> dict[str, int]:
    """Drop re-solves per drive from a run's stages (``StageTimer.as_dict``, metrics.json
    "stages"): each drive's own stage and its share of side-by-side ones."""
    out: dict[str, int] = {}
    for name, v in stages.items():
        if name.startswith(DROP_STAGE):
            for drive in name[len(DROP_STAGE) :].split("+"):
                out[drive] = out.get(drive, 0) + int(v["calls"])
    return out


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
        self._second_thread: ThreadPoolExecutor | None = None  # ``fields``' thread for a second drive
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
        offset = self._offset(source_offset)
        before = solver.expansion_build_seconds
        with self.timer.stage(DROP_STAGE + name):
            fld = solver.solve(self.scene.drive(name), drop=surface, drop_source_offset=offset)
        self.expansion_build_seconds += solver.expansion_build_seconds - before
        return fld

    def _offset(self, source_offset):
        """The drop sources' offset: the caller's, else the scene's numerics.dpsm.drop_source_offset
        (not the solver's own numerics: a cached solver may have come from another scene)."""
        return self.scene.numerics.dpsm.drop_source_offset if source_offset is None else source_offset

    def fields(self, names: list[str], surface: SurfacePoints, source_offset=None) -> dict[str, DPSMField]:
        """``field(name, surface, source_offset)`` of each drive of ``names``.  Two drives are
        re-solved side by side, the second on a thread of its own, when numba runs on two
        threads or more (the run's thread budget; one thread: in turn) and both re-solves are
        the compressed ones (``DPSMSolver.prepare``, which builds any expansion first, here):
        each is then dense work on its own thread's BLAS (``threads.serial_blas``), the same bits
        as in turn.  Timed as one stage, dpsm_drop_<f1>+<f2>, the wall time of both."""
        solvers = [self.solver(name) for name in names]  # walls first
        # in turn: one drive, one thread, or two drives at one frequency (one shared solver,
        # dpsm.solver_for)
        if len(names) != 2 or numba.get_num_threads() < 2 or solvers[0] is solvers[1]:
            return {name: self.field(name, surface, source_offset) for name in names}
        drives = [self.scene.drive(name) for name in names]
        offset = self._offset(source_offset)
        before = sum(sv.expansion_build_seconds for sv in solvers)
        with self.timer.stage(DROP_STAGE + "+".join(names)):
            compressed = [sv.prepare(d, surface, offset) for sv, d in zip(solvers, drives)]
            if all(compressed):
                if self._second_thread is None:
                    self._second_thread = ThreadPoolExecutor(1, thread_name_prefix="levdrop-dpsm")
                # one BLAS thread for both, set here around both: OpenBLAS's pthreads build keeps
                # the "thread-local" count in one global, so a block that ended on one thread
                # would give the other BLAS's threads mid-solve (measured: the bits then varied)
                with serial_blas():
                    second = self._second_thread.submit(
                        solvers[1].solve, drives[1], drop=surface, drop_source_offset=offset
                    )
                    try:
                        first = solvers[0].solve(drives[0], drop=surface, drop_source_offset=offset)
                    finally:
                        result = second.result()  # waits (and raises) even when the first failed
                out = dict(zip(names, (first, result)))
            else:
                out = {
                    name: sv.solve(d, drop=surface, drop_source_offset=offset)
                    for name, sv, d in zip(names, solvers, drives)
                }
        self.expansion_build_seconds += sum(sv.expansion_build_seconds for sv in solvers) - before
        return out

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
        fields = self.fields(self.needed_drives, drop, source_offset)
        if "f1" in fields:
            with self.timer.stage("radiation_pressure"):
                prad = radiation_pressure(fields["f1"], surface.points)
        if "f2" in fields:
            f2 = fields["f2"]
            with self.timer.stage("reynolds_shear"):
                # u_n != 0 between collocation points is small; kappa u_n is dropped (stress.py)
                tau = reynolds_shear(
                    f2, surface.points, surface.normals, self.scene.medium.kinematic_viscosity
                )
        return SurfaceStresses(surface, prad, tau, fields)
