"""Import k-wave-python without the network (STUDY section 8).

k-wave-python 0.6.2 ends its package ``__init__`` with the module-level statement

    if not binaries_present():
        install_binaries()

which downloads the C++ k-Wave binaries from GitHub at *import time*.  Offline the
download raises ``URLError`` (only ``TimeoutError`` is caught), so a plain
``import kwave`` fails; before failing it also creates ``kwave/bin/<os>/`` inside
site-packages.  levdrop only uses the NumPy backend
(``kspaceFirstOrder(..., backend="python")``), which needs no binary.

:func:`import_kwave` loads the installed ``kwave/__init__.py`` through an ordinary
module spec but executes it with that one trailing statement removed (located in the
parsed module, not by line number).  Nothing in site-packages is modified; every
submodule (``kwave.kgrid``, ``kwave.solvers.kspace_solver``, ...) is then imported the
normal way.  If a future k-wave-python changes the statement, the adapter refuses
with an ImportError instead of guessing — the download must never run silently.

Importing this module runs :func:`import_kwave` once (it only executes the small
package ``__init__``, ~0.1 s; the solver submodules load lazily), so after
``import levdrop.validation.kwave_adapter`` a plain ``from kwave.kgrid import ...``
is safe too.  Every levdrop module that needs k-Wave imports this module first; an
``import kwave`` that runs *before* it would still try the download.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
import threading
from types import ModuleType

import numpy as np
import scipy.fft

_LOCK = threading.Lock()
SUPPORTED_VERSIONS = ("0.6.2",)


def _is_binary_download(node: ast.stmt) -> bool:
    """True for the module-level ``if not binaries_present(): install_binaries()``."""
    if not isinstance(node, ast.If):
        return False
    calls = {n.func.id for n in ast.walk(node) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    return "binaries_present" in calls and ("install_binaries" in calls or "download_binaries" in calls)


def import_kwave() -> ModuleType:
    """Return the ``kwave`` package, imported without its binary download (never touches the network)."""
    with _LOCK:
        mod = sys.modules.get("kwave")
        if mod is not None:
            return mod
        spec = importlib.util.find_spec("kwave")
        if spec is None or spec.origin is None:
            raise ImportError("k-wave-python is not installed (pip install k-wave-python==0.6.2)")
        with open(spec.origin, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), filename=spec.origin)
        keep = [node for node in tree.body if not _is_binary_download(node)]
        if len(keep) != len(tree.body) - 1:
            raise ImportError(
                f"{spec.origin}: expected exactly one module-level binary-download statement, found "
                f"{len(tree.body) - len(keep)}; levdrop's k-Wave adapter supports k-wave-python "
                f"{', '.join(SUPPORTED_VERSIONS)}"
            )
        tree.body = keep
        code = compile(tree, spec.origin, "exec")
        mod = importlib.util.module_from_spec(spec)  # sets __path__, so submodules import normally
        sys.modules["kwave"] = mod
        try:
            exec(code, mod.__dict__)
        except BaseException:
            del sys.modules["kwave"]
            raise
        return mod


def kwave_solver():
    """The pieces of k-wave-python levdrop uses: (kWaveGrid, kWaveMedium, kSource, kSensor,
    kspaceFirstOrder)."""
    import_kwave()
    from kwave.kgrid import kWaveGrid
    from kwave.kmedium import kWaveMedium
    from kwave.ksensor import kSensor
    from kwave.ksource import kSource
    from kwave.kspaceFirstOrder import kspaceFirstOrder

    return kWaveGrid, kWaveMedium, kSource, kSensor, kspaceFirstOrder


class ScipyFFTNumpy:
    """The array namespace k-wave-python's NumPy backend steps with, its ``fft`` scipy's.

    ``kwave.solvers.kspace_solver.Simulation`` computes through ``self.xp``, the module
    ``numpy`` on the CPU (``cupy`` on a GPU: the namespace is meant to be swapped).  Each
    step of the 3D box is ~16 complex n-D FFTs, 77 % of its time.  ``numpy.fft.fftn`` loops
    over the axes in Python, a copy per axis; ``scipy.fft.fftn`` runs the same pocketfft
    algorithm in one C++ call.  Measured on the full profile's 3D f1 box (108 x 108 x 24, one
    thread, 120 steps, two alternating rounds): 13.7 / 12.4 s with numpy's, 9.6 / 8.3 s with
    scipy's, the steady amplitude equal to 3.5e-15 of its maximum (round-off;
    tests/test_kwave.py checks 1e-12).  Everything else is numpy's own function.
    """

    fft = scipy.fft

    def __getattr__(self, name):
        return getattr(np, name)


def use_scipy_fft(simulation) -> None:
    """Make a ``Simulation`` (before its ``setup``) compute its FFTs with scipy's (``ScipyFFTNumpy``).

    Refuses (AttributeError) if the installed k-wave-python has no ``xp`` namespace to swap, so a
    future release cannot silently keep numpy's or lose the swap."""
    if getattr(simulation, "xp", None) is not np:
        raise AttributeError(
            f"{type(simulation).__name__} has no numpy namespace 'xp' to swap; levdrop's k-Wave "
            f"adapter supports k-wave-python {', '.join(SUPPORTED_VERSIONS)}"
        )
    simulation.xp = ScipyFFTNumpy()


import_kwave()  # see the module docstring: from here on ``import kwave.*`` is offline-safe
