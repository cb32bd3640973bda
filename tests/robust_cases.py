"""Bad input and faults for tests/test_robust.py (default suite) and tests/test_faults.py (slow).

``BAD_INPUT``: classes of bad input, each a Hypothesis strategy of ``Case``s built from the
shipped scenes (mutated files and ``--set`` strings); every case must be refused by the CLI
with exit status 2 and one line ``levdrop: error: KEY: ...`` naming ``Case.key``, no
traceback, nothing created or removed in ``--out``, within ``CASE_SECONDS`` and
``CASE_MEGABYTES``.  ``numeric_keys`` lists every numeric key of a scene (from the schema),
for the NaN/inf test of every key.  ``run_cli`` runs the CLI in a subprocess and measures
its wall time and peak memory (``os.wait4`` in a launcher: the child's own ru_maxrss);
``run_cli_preloaded`` runs it as a child of a fork server that has imported it (the kill-and-resume
runs; no interpreter start, no peak memory of its own); ``tree_state``
fingerprints a directory.  ``SMALL_RUN``: the a/6 run the kill tests interrupt.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import io
import json
import math
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import yaml
from hypothesis import strategies as st

from levdrop.scene import schema

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "data" / "scenes"
SHIPPED = sorted(p.stem for p in SCENES.glob("*.yaml"))
# the acceptance bounds of one refused case (issue 12)
CASE_SECONDS = 5.0
CASE_MEGABYTES = 500.0

# the small run the kill tests interrupt: the static drop at a/6 (897 particles), deformed so
# that it oscillates, snapshots every coupling interval (4 MPS steps of 50 us)
SMALL_SCENE = SCENES / "mps_static_drop.yaml"
SMALL_RUN = {
    "numerics.mps.particle_spacing": 1.0e-3 / 6,
    "numerics.snapshot_interval": 2.0e-4,
    "drop.initial.deformation_l2": 0.05,
}


def small_sets(end_time: float) -> list[str]:
    return [f"--set={k}={v!r}" for k, v in {**SMALL_RUN, "numerics.end_time": end_time}.items()]


# ----------------------------------------------------------------------------- the CLI
@dataclass
class Outcome:
    returncode: int
    stderr: str
    seconds: float
    megabytes: float  # peak: the child's ru_maxrss (subprocess) or tracemalloc's peak (in process)


# The CLI is started by a small launcher process, which waits for it with os.wait4.  Linux
# carries a process's peak RSS across fork and exec (exec_mmap keeps the old mm's high-water
# mark in ru_maxrss, and vfork shares the parent's mm), so a child forked straight from a
# pytest process that has grown to 1.3 GB reports 1.3 GB whatever it does.  The launcher is
# a fresh interpreter (~10 MB), so its child's ru_maxrss is the CLI's own peak.
_LAUNCHER = """
import os, subprocess, sys, time
timeout = float(sys.argv[1])
proc = subprocess.Popen(sys.argv[2:], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
t0 = time.perf_counter()
while True:
    pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
    if pid:
        break
    if time.perf_counter() - t0 > timeout:
        proc.kill()
        pid, status, usage = os.wait4(proc.pid, 0)
        break
    time.sleep(0.01)
sys.stdout.write(f"{os.waitstatus_to_exitcode(status)} {usage.ru_maxrss}")
"""


def run_cli(args: list[str], env: dict | None = None, timeout: float = 120.0, cwd=None) -> Outcome:
    """``python -m levdrop.cli ARGS`` in a subprocess; its wall time and its own peak RSS."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        launcher = subprocess.run(
            [sys.executable, "-c", _LAUNCHER, str(timeout), sys.executable, "-m", "levdrop.cli", *args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=err,
            env={**os.environ, **(env or {})},
            cwd=cwd,
            check=True,
        )
        seconds = time.perf_counter() - t0
        returncode, maxrss_kb = (int(v) for v in launcher.stdout.split())
        err.seek(0)
        text = err.read().decode(errors="replace")
    return Outcome(returncode, text, seconds, maxrss_kb / 1024.0)


# The kill-and-resume tests start ~90 runs of `levdrop run`.  A fresh interpreter spends ~1 s
# of such a small run's ~2 s importing numpy, scipy, numba and pandas and setting up numba's
# CPU target before the first step.  What those tests examine is what a run leaves on disk when
# it is killed, and what --resume makes of it, not the interpreter's start.  So they start the
# CLI as a child forked from one interpreter that has imported levdrop's run path already
# (tests/cli_server.py, started once per session).  The child is a process of its own:
# LEVDROP_FAULT's SIGKILL kills it and only it, and its files are real files.  It runs
# ``levdrop.cli.main(ARGS)`` and exits with the status `python -m levdrop.cli` would.  The
# fuzz's refusals, the reference runs, the random-instant kills and the two-process lock test
# still start a fresh interpreter (``run_cli``), so the real start is tested too.  Measured (a/6,
# 1 ms, two rounds): a run 1.6-1.8 -> 0.35-0.45 s, a killed run 1.2-1.4 -> 0.2-0.3 s, a resume
# 1.7-1.8 -> 0.3-0.5 s.
_SERVER: subprocess.Popen | None = None


def _cli_server() -> subprocess.Popen:
    global _SERVER
    if _SERVER is None or _SERVER.poll() is not None:
        _SERVER = subprocess.Popen(
            [sys.executable, str(Path(__file__).with_name("cli_server.py"))],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        atexit.register(_stop_cli_server, _SERVER)
    return _SERVER


def _stop_cli_server(server: subprocess.Popen) -> None:
    server.stdin.close()  # the server stops at the end of its stdin
    server.wait(timeout=60)


def _answer(server: subprocess.Popen, timeout: float) -> dict | None:
    """The server's next JSON line, or None after ``timeout`` seconds."""
    ready, _, _ = select.select([server.stdout], [], [], timeout)
    return json.loads(server.stdout.readline()) if ready else None


def run_cli_preloaded(args: list[str], env: dict | None = None, timeout: float = 120.0, cwd=None) -> Outcome:
    """``levdrop.cli.main(ARGS)`` in a child of the fork server (comment above): its exit status
    (a negative signal number if killed), stderr and wall time; no peak memory (a forked child
    counts the server's pages).  ``env`` may set LEVDROP_FAULT only: the child has the libraries
    as the server imported them, so a variable read at import (NUMBA_NUM_THREADS, ...) must be
    the server's."""
    extra = dict(env or {})
    if set(extra) - {"LEVDROP_FAULT"}:
        raise ValueError(
            f"run_cli_preloaded sets LEVDROP_FAULT only, not {sorted(set(extra) - {'LEVDROP_FAULT'})}"
        )
    server = _cli_server()
    with tempfile.NamedTemporaryFile() as err:
        t0 = time.perf_counter()
        request = {
            "args": list(args),
            "env": {**os.environ, **extra},
            "cwd": cwd and str(cwd),
            "err": err.name,
        }
        server.stdin.write(json.dumps(request) + "\n")
        server.stdin.flush()
        pid = _answer(server, 60.0)["pid"]
        done = _answer(server, timeout)
        if done is None:
            os.kill(pid, signal.SIGKILL)
            done = _answer(server, 60.0)
        seconds = time.perf_counter() - t0
        text = Path(err.name).read_text(errors="replace")
    return Outcome(done["status"], text, seconds, math.nan)


def main_in_process(args: list[str]) -> Outcome:
    """``levdrop.cli.main(ARGS)`` in this process: exit status, stderr, wall time, and the peak
    of the memory Python and numpy allocated during the call (tracemalloc)."""
    from levdrop.cli import main

    err = io.StringIO()
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stderr(err):
            try:
                rc = main(args)
            except SystemExit as exc:  # argparse
                rc = exc.code if isinstance(exc.code, int) else 2
    finally:
        seconds = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return Outcome(rc, err.getvalue(), seconds, peak / 2**20)


def tree_state(path: Path) -> dict | None:
    """Every file and directory under ``path`` (hidden ones too) with size, mtime and content
    hash; None if ``path`` does not exist."""
    path = Path(path)
    if not path.exists():
        return None
    if path.is_file():
        return {
            ".": (path.stat().st_size, path.stat().st_mtime_ns, hashlib.sha1(path.read_bytes()).hexdigest())
        }
    out = {}
    for f in sorted(path.rglob("*")):
        rel = str(f.relative_to(path))
        if f.is_dir():
            out[rel] = "dir"
        else:
            out[rel] = (f.stat().st_size, f.stat().st_mtime_ns, hashlib.sha1(f.read_bytes()).hexdigest())
    return out


def assert_refused(outcome: Outcome, key: str, where: str = "", bounds: bool = True) -> None:
    """Exit 2, one line naming ``key`` first, no traceback, within the bounds (``bounds``: the
    wall time and peak memory of a fresh interpreter; off for a fork-server child)."""
    lines = outcome.stderr.strip().splitlines()
    assert outcome.returncode == 2, f"{where}: exit {outcome.returncode}: {outcome.stderr[-2000:]}"
    assert len(lines) == 1, f"{where}: {len(lines)} lines: {outcome.stderr[-2000:]}"
    assert "Traceback" not in outcome.stderr
    assert lines[0].startswith(f"levdrop: error: {key}:"), f"{where}: expected key {key!r}: {lines[0]}"
    if bounds:
        assert outcome.seconds < CASE_SECONDS, f"{where}: {outcome.seconds:.2f} s"
        assert outcome.megabytes < CASE_MEGABYTES, f"{where}: {outcome.megabytes:.0f} MB"


# ----------------------------------------------------------------------------- scenes
def scene_doc(name: str) -> dict:
    return yaml.safe_load((SCENES / f"{name}.yaml").read_text())


def _numeric(node: dict, doc, prefix: str):
    kind = node.get("type")
    kinds = kind if isinstance(kind, list) else [kind]
    if "number" in kinds or "integer" in kinds:
        yield prefix, node
    elif "array" in kinds:
        n = len(doc) if isinstance(doc, list) else node.get("minItems", 0)
        for i in range(n):
            item = doc[i] if isinstance(doc, list) and i < len(doc) else None
            yield from _numeric(node.get("items", {}), item, f"{prefix}.{i}")
    elif "object" in kinds or "properties" in node:
        props = node.get("properties", {})
        here = doc if isinstance(doc, dict) else {}
        for k, sub in props.items():
            yield from _numeric(sub, here.get(k), f"{prefix}.{k}" if prefix else k)
        extra = node.get("additionalProperties")
        if isinstance(extra, dict):
            for k in here:
                if k not in props:
                    yield from _numeric(extra, here[k], f"{prefix}.{k}" if prefix else k)


def numeric_keys(name: str) -> dict[str, dict]:
    """Every numeric key of the shipped scene ``name`` (defaults included), dotted as --set
    takes it, with its schema entry."""
    return dict(_numeric(schema(), scene_doc(name), ""))


def set_path(doc: dict, key: str, value) -> dict:
    """``doc`` with the dotted ``key`` set (blocks created, list items by index)."""
    parts = key.split(".")
    node = doc
    for p in parts[:-1]:
        if isinstance(node, list):
            node = node[int(p)]
        else:
            node = node.setdefault(p, {})
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value
    return doc


def delete_path(doc: dict, key: str) -> dict:
    parts = key.split(".")
    node = doc
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    del node[int(parts[-1]) if isinstance(node, list) else parts[-1]]
    return doc


# ----------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class Case:
    """One bad input: a command on a scene (shipped, or a file made from ``files``)."""

    cls: str
    key: str  # the message starts with "levdrop: error: KEY:"; {scene} = the scene's path
    sets: tuple[str, ...] = ()
    scene: str = "article_a1p0"  # a shipped scene, or a name in ``files``, or an absolute path
    files: tuple[tuple[str, bytes], ...] = ()
    command: str = "run"  # run | validate | field
    extra: tuple[str, ...] = ()  # further arguments ({dir}: the case's directory)
    out: str = "finished"  # run/field --out: "finished" (a finished run's directory) or "absent"

    def scene_path(self, work: Path) -> str:
        names = dict(self.files)
        if self.scene in names:
            return str(work / self.scene)
        if self.scene.startswith("/"):
            return self.scene
        return str(SCENES / f"{self.scene}.yaml")

    def argv(self, work: Path, finished: Path) -> tuple[list[str], Path]:
        """The command line, and the --out path whose state must not change."""
        for name, data in self.files:
            target = work / name
            if data == b"<dir>":
                target.mkdir(exist_ok=True)
            else:
                target.write_bytes(data)
        scene = self.scene_path(work)
        extra = [a.replace("{dir}", str(work)) for a in self.extra]
        sets = [f"--set={s}" for s in self.sets]
        if self.command == "validate":
            return ["validate", scene, *sets, *extra], work / "untouched"
        if self.command == "field":
            out = work / "field_out.csv"
            return ["field", scene, *sets, *extra, "--out", str(out)], out
        out = finished if self.out == "finished" else work / "absent_run"
        if "--out" in extra:
            out = Path(extra[extra.index("--out") + 1])
            return ["run", scene, *sets, *extra], out
        return ["run", scene, *sets, *extra, "--out", str(out)], out

    def expected_key(self, work: Path) -> str:
        return self.key.replace("{scene}", self.scene_path(work))


def _yaml_bytes(doc) -> bytes:
    return yaml.safe_dump(doc, sort_keys=False).encode()


def mutated(name: str, edit: Callable[[dict], dict]) -> tuple[tuple[str, bytes], ...]:
    return (("scene.yaml", _yaml_bytes(edit(scene_doc(name)))),)


ARTICLE_NUMERIC = numeric_keys("article_a1p0")
SCALAR_NUMERIC = [k for k, v in ARTICLE_NUMERIC.items() if not k.split(".")[-1].isdigit()]
NULLABLE = {k for k, v in ARTICLE_NUMERIC.items() if isinstance(v.get("type"), list) and "null" in v["type"]}
LISTS = ["box.size", "drop.centre", "drop.initial.spin", "drop.initial.velocity"]
NONFINITE_TEXT = [".nan", "nan", "NaN", ".NaN", ".inf", "inf", "-.inf", "-inf", "Infinity", "1e999", "-1e999"]
POSITIVE = [k for k, v in ARTICLE_NUMERIC.items() if "exclusiveMinimum" in v and v["exclusiveMinimum"] == 0]
NON_NEGATIVE = [k for k, v in ARTICLE_NUMERIC.items() if v.get("minimum") == 0]
BOUNDED_ABOVE = {
    k: v.get("maximum", v.get("exclusiveMaximum"))
    for k, v in ARTICLE_NUMERIC.items()
    if "maximum" in v or "exclusiveMaximum" in v
}
BOUNDED_BELOW = {
    k: v.get("minimum", v.get("exclusiveMinimum"))
    for k, v in ARTICLE_NUMERIC.items()
    if (v.get("minimum") or 0) > 0 or (v.get("exclusiveMinimum") or 0) > 0 or (v.get("minimum") or 0) < 0
}
ENUMS = {
    "drop.model": ["fluid", "rigid"],
    "numerics.mps.lattice": ["ring_shells", "spherical_shells", "cubic"],
    "numerics.mps.pressure_gradient": ["conservative", "standard", "difference"],
    "numerics.mps.viscosity_operator": ["central", "standard"],
    "numerics.mps.surface_detection": ["cone", "number_density"],
    "numerics.mps.curvature_form": ["kernel", "fit"],
    "numerics.mps.boundary_pressure": ["normal_area", "normal", "deficiency"],
    "numerics.mps.ppe_preconditioner": ["two_level", "jacobi"],
    "air_drag.model": ["stokes", "article"],
    "drives.f1.faces.0.face": ["x-", "x+", "y-", "y+", "z-", "z+"],
}
REQUIRED = [
    "name",
    "box",
    "medium",
    "drop",
    "drives",
    "effects",
    "box.size",
    "medium.density",
    "medium.sound_speed",
    "drop.radius",
    "drop.centre",
    "drop.material",
    "drop.material.density",
    "drop.material.surface_tension",
    "drop.material.kinematic_viscosity",
    "drives.f1.frequency",
    "drives.f1.faces",
    "drives.f1.faces.0.face",
    "drives.f1.faces.0.amplitude",
]
WORDS = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=2, max_size=10)


def _set(cls, dotted, text, scene="article_a1p0", key=None, **kw) -> Case:
    """``--set DOTTED=TEXT``; the message must name ``key`` (default: DOTTED, as written)."""
    return Case(cls, key or dotted, sets=(f"{dotted}={text}",), scene=scene, **kw)


def _beyond(bound, factor: float) -> str:
    """A value above a schema maximum (an integer one for an integer bound)."""
    return str(int(bound * factor) + 1) if isinstance(bound, int) else repr(bound * factor)


def _below(bound, fraction: float) -> str:
    """A value below a schema minimum (fraction in [0, 0.9])."""
    if isinstance(bound, int):
        return str(int(bound * fraction))
    return repr(bound * fraction if bound > 0 else bound * (1.1 + fraction))


def _get(doc, key: str):
    node = doc
    for p in key.split("."):
        node = node[int(p)] if isinstance(node, list) else node[p]
    return node


def _present(doc, key: str) -> bool:
    try:
        _get(doc, key)
    except (KeyError, IndexError, TypeError):
        return False
    return True


def _log_uniform(lo: float, hi: float):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: float(f"{10.0**e:.6g}"))


def _alias_bomb(levels: int, fan: int) -> str:
    lines = ["a0: &a0 [" + ",".join(["x"] * fan) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * fan) + "]")
    return "\n".join(lines) + "\n"


def _flow_bomb(levels: int, fan: int) -> str:
    return "{" + ", ".join(line for line in _alias_bomb(levels, fan).splitlines()) + "}"


OUT = st.sampled_from(["finished", "absent"])
SHIPPED_FLUID = [n for n in SHIPPED if scene_doc(n)["drop"].get("model", "fluid") == "fluid"]


def _nonfinite_set():
    def build(scene, data):
        keys = sorted(numeric_keys(scene))
        return st.tuples(st.sampled_from(keys), st.sampled_from(NONFINITE_TEXT), OUT).map(
            lambda t: _set("nonfinite_set", t[0], t[1], scene=scene, out=t[2])
        )

    return st.sampled_from(SHIPPED).flatmap(lambda s: build(s, None))


def _mut(cls, key, edit, scene="article_a1p0", **kw) -> Case:
    return Case(cls, key, scene="scene.yaml", files=mutated(scene, edit), **kw)


BAD_INPUT: dict[str, st.SearchStrategy[Case]] = {
    # ---- non-finite numbers (files and --set alike)
    "nonfinite_set": _nonfinite_set(),
    "nonfinite_file": st.tuples(
        st.sampled_from(sorted(ARTICLE_NUMERIC)), st.sampled_from([math.nan, math.inf, -math.inf])
    ).map(lambda t: _mut("nonfinite_file", t[0], lambda d: set_path(d, t[0], t[1]))),
    "nonfinite_in_list": st.tuples(
        st.sampled_from(LISTS), st.integers(0, 2), st.sampled_from([".nan", ".inf", "-.inf"])
    ).map(
        lambda t: _set(
            "nonfinite_in_list",
            t[0],
            "[" + ", ".join(t[2] if i == t[1] else "0.0" for i in range(3)) + "]",
            key=f"{t[0]}.{t[1]}",
        )
    ),
    "nonfinite_points": st.sampled_from(["nan", "inf", "-inf"]).map(
        lambda v: Case(
            "nonfinite_points",
            "--points",
            command="field",
            files=(("p.csv", f"x,y,z\n0,0,{v}\n".encode()),),
            extra=("--drive", "f1", "--points", "{dir}/p.csv"),
        )
    ),
    # ---- types
    "string_for_number": st.tuples(
        st.sampled_from(sorted(ARTICLE_NUMERIC)),
        st.sampled_from(["abc", "one millimetre", "x1", "1,5", "0x"]),
    ).map(lambda t: _set("string_for_number", t[0], t[1])),
    "bool_for_number": st.tuples(
        st.sampled_from(sorted(ARTICLE_NUMERIC)), st.sampled_from(["true", "false", "yes", "no", "on", "off"])
    ).map(lambda t: _set("bool_for_number", t[0], t[1])),
    "null_for_number": st.sampled_from(sorted(set(ARTICLE_NUMERIC) - NULLABLE)).map(
        lambda k: _set("null_for_number", k, "null")
    ),
    "list_for_scalar": st.sampled_from(SCALAR_NUMERIC).map(lambda k: _set("list_for_scalar", k, "[1, 2]")),
    "mapping_for_scalar": st.sampled_from(SCALAR_NUMERIC).map(
        lambda k: _set("mapping_for_scalar", k, "{a: 1}")
    ),
    "float_for_integer": st.tuples(
        st.sampled_from(["numerics.dpsm.drop_surface_points", "numerics.dpsm.wall_points_per_cell"]),
        st.floats(1.01, 3.99).filter(lambda x: x != int(x)),
    ).map(lambda t: _set("float_for_integer", t[0], repr(t[1]))),
    # ---- bounds of the schema
    "negative_where_positive": st.tuples(
        st.sampled_from(POSITIVE + NON_NEGATIVE), _log_uniform(1e-12, 1e6).map(lambda x: -x)
    ).map(lambda t: _set("negative_where_positive", t[0], repr(t[1]))),
    "zero_where_positive": st.sampled_from(POSITIVE).map(lambda k: _set("zero_where_positive", k, "0.0")),
    "above_maximum": st.tuples(st.sampled_from(sorted(BOUNDED_ABOVE)), st.floats(1.5, 100.0)).map(
        lambda t: _set("above_maximum", t[0], _beyond(BOUNDED_ABOVE[t[0]], t[1]))
    ),
    "below_minimum": st.tuples(st.sampled_from(sorted(BOUNDED_BELOW)), st.floats(0.0, 0.9)).map(
        lambda t: _set("below_minimum", t[0], _below(BOUNDED_BELOW[t[0]], t[1]))
    ),
    # ---- structure
    "unknown_key_set": st.tuples(st.sampled_from(SCALAR_NUMERIC), st.sampled_from("sxq_")).map(
        lambda t: _set("unknown_key_set", t[0] + t[1], "1.0")
    ),
    "unknown_key_file": st.tuples(
        st.sampled_from(["", "drop", "medium", "numerics", "numerics.mps", "box", "drop.material"]),
        WORDS.map(lambda w: "zz" + w),
    ).map(
        lambda t: _mut(
            "unknown_key_file",
            f"{t[0]}.{t[1]}" if t[0] else t[1],
            lambda d: set_path(d, f"{t[0]}.{t[1]}".strip("."), 1),
        )
    ),
    "missing_required": st.sampled_from(REQUIRED).map(
        lambda k: _mut("missing_required", k, lambda d: delete_path(d, k))
    ),
    "bad_enum": st.tuples(st.sampled_from(sorted(ENUMS)), WORDS)
    .filter(lambda t: t[1] not in ENUMS[t[0]])
    .map(lambda t: _set("bad_enum", t[0], t[1])),
    "unknown_effect": st.tuples(WORDS.map(lambda w: "zz" + w), st.integers(0, 3)).map(
        lambda t: _mut(
            "unknown_effect",
            f"effects.{min(t[1], len(scene_doc('article_a1p0')['effects']))}",
            lambda d: {**d, "effects": d["effects"][: t[1]] + [t[0]] + d["effects"][t[1] :]},
        )
    ),
    "duplicate_effect": st.integers(0, 7).map(
        lambda i: _mut(
            "duplicate_effect", "effects", lambda d: {**d, "effects": d["effects"] + [d["effects"][i]]}
        )
    ),
    "wrong_list_length": st.tuples(st.sampled_from(LISTS), st.sampled_from([0, 1, 2, 4, 5])).map(
        lambda t: _set("wrong_list_length", t[0], "[" + ", ".join(["0.0"] * t[1]) + "]")
    ),
    "scene_not_a_mapping": st.sampled_from(
        [b"- a\n- b\n", b"42\n", b"just some words\n", b"[1, 2, 3]\n"]
    ).map(lambda b: Case("scene_not_a_mapping", "{scene}", scene="scene.yaml", files=(("scene.yaml", b),))),
    "empty_scene": st.sampled_from([b"", b"# nothing here\n", b"---\n"]).map(
        lambda b: Case("empty_scene", "name", scene="scene.yaml", files=(("scene.yaml", b),))
    ),
    # ---- physics a schema cannot check
    "drop_outside_box": st.tuples(st.integers(0, 2), st.floats(0.0, 0.2), st.sampled_from([-1, 1])).map(
        lambda t: _set(
            "drop_outside_box",
            "drop.centre",
            "["
            + ", ".join(
                repr(t[2] * ([0.063, 0.063, 0.01415][t[0]] - 0.999e-3 + t[1])) if i == t[0] else "0.0"
                for i in range(3)
            )
            + "]",
        )
    ),
    "drop_larger_than_box": _log_uniform(0.01416, 10.0).map(
        lambda a: _set("drop_larger_than_box", "drop.radius", repr(a))
    ),
    "source_offset_beyond_radius": _log_uniform(1.0e-3, 0.01).map(
        lambda x: _set("source_offset_beyond_radius", "numerics.dpsm.drop_source_offset", repr(x))
    ),
    "spacing_beyond_radius": _log_uniform(1.0e-3, 0.01).map(
        lambda x: _set("spacing_beyond_radius", "numerics.mps.particle_spacing", repr(x))
    ),
    "wall_offset_beyond_box": _log_uniform(0.01416, 1.0).map(
        lambda x: _set("wall_offset_beyond_box", "numerics.dpsm.wall_source_offset", repr(x))
    ),
    "wall_spacing_beyond_box": _log_uniform(0.0284, 1.0).map(
        lambda x: _set("wall_spacing_beyond_box", "numerics.dpsm.wall_source_spacing", repr(x))
    ),
    "effect_without_its_field": st.sampled_from(
        ["[radiation_pressure, surface_tension]", "[reynolds_shear, levitation_field, viscosity]"]
    ).map(lambda e: _set("effect_without_its_field", "effects", e)),
    "field_without_drive": st.sampled_from(["[levitation_field]", "[rotation_field, surface_tension]"]).map(
        lambda e: _set("field_without_drive", "effects", e, scene="mps_static_drop")
    ),
    "face_listed_twice": st.sampled_from(["x-", "y-"]).map(
        lambda f: Case(
            "face_listed_twice",
            "drives.f2.faces",
            sets=(f"drives.f2.faces.{0 if f == 'y-' else 1}.face={f}",),
        )
    ),
    "effect_that_does_nothing": st.sampled_from(
        [
            "drop.material.surface_tension",
            "drop.material.kinematic_viscosity",
            "gravity",
            "medium.kinematic_viscosity",
        ]
    ).map(lambda k: _set("effect_that_does_nothing", k, "0.0")),
    "traction_that_does_nothing": st.just(
        Case(
            "traction_that_does_nothing",
            "tractions",
            scene="mps_static_drop",
            sets=("effects=[surface_tension, prescribed_traction]", "tractions.pressure=0.0"),
        )
    ),
    "zero_end_time": st.sampled_from(["0", "0.0", "-1.0e-3"]).map(
        lambda v: _set("zero_end_time", "numerics.end_time", v)
    ),
    "step_above_stability": _log_uniform(2.0e-4, 1.0).map(
        lambda x: _set("step_above_stability", "numerics.mps.time_step", repr(x), scene="mps_static_drop")
    ),
    "rigid_drop_run": st.just(_set("rigid_drop_run", "drop.model", "rigid")),
    # ---- work and memory (levdrop.limits)
    "too_many_particles": _log_uniform(1.0e-9, 1.5e-5).map(
        lambda x: _set("too_many_particles", "numerics.mps.particle_spacing", repr(x))
    ),
    "too_many_wall_sources": _log_uniform(1.0e-7, 1.2e-3).map(
        lambda x: _set("too_many_wall_sources", "numerics.dpsm.wall_source_spacing", repr(x))
    ),
    "too_many_drop_points": _log_uniform(2.0e4, 1.0e12).map(
        lambda x: _set("too_many_drop_points", "numerics.dpsm.drop_surface_points", str(int(x)))
    ),
    "too_many_steps_time_step": _log_uniform(1.0e-13, 1.0e-9).map(
        lambda x: _set("too_many_steps_time_step", "numerics.mps.time_step", repr(x))
    ),
    "too_many_steps_end_time": _log_uniform(1.0e2, 1.0e12).map(
        lambda x: _set("too_many_steps_end_time", "numerics.end_time", repr(x))
    ),
    "too_many_steps_interval": _log_uniform(1.0e-13, 1.0e-9).map(
        lambda x: _set("too_many_steps_interval", "numerics.coupling_interval", repr(x))
    ),
    "too_many_steps_safety": _log_uniform(1.0e-12, 1.0e-5).map(
        lambda x: _set("too_many_steps_safety", "numerics.mps.safety_factor", repr(x))
    ),
    "too_much_memory": _log_uniform(1.0e-4, 1.0e-3).map(
        lambda x: _set(
            "too_much_memory",
            "numerics.dpsm.wall_source_spacing",
            repr(x),
            extra=("--limit", "unknowns=1e12"),
        )
    ),
    # ---- YAML and files
    "yaml_syntax": st.sampled_from(["key: [unclosed", "\tname: tab", "a: b: c", "- [", "{a: 1"]).map(
        lambda bad: Case(
            "yaml_syntax",
            "{scene}",
            scene="scene.yaml",
            files=(("scene.yaml", (SCENES / "article_a1p0.yaml").read_bytes() + f"\n{bad}\n".encode()),),
        )
    ),
    "alias_bomb_file": st.tuples(st.integers(6, 40), st.integers(8, 12)).map(
        lambda t: Case(
            "alias_bomb_file",
            "{scene}",
            scene="scene.yaml",
            files=(("scene.yaml", _alias_bomb(t[0], t[1]).encode()),),
        )
    ),
    "alias_bomb_in_key": st.tuples(
        st.sampled_from(["drop.radius", "effects", "box.size"]), st.integers(6, 30)
    ).map(lambda t: _set("alias_bomb_in_key", t[0], _flow_bomb(t[1], 10))),
    "recursive_alias": st.sampled_from([b"a: &a [*a]\n", b"a: &a {b: *a}\n"]).map(
        lambda b: Case("recursive_alias", "{scene}", scene="scene.yaml", files=(("scene.yaml", b),))
    ),
    "binary_scene": st.binary(min_size=0, max_size=2000).map(
        lambda b: Case(
            "binary_scene", "{scene}", scene="scene.yaml", files=(("scene.yaml", b"\xff\xfe" + b),)
        )
    ),
    "oversized_scene": st.sampled_from(["/dev/zero", "big"]).map(
        lambda which: (
            Case("oversized_scene", "{scene}", scene="/dev/zero")
            if which == "/dev/zero"
            else Case(
                "oversized_scene",
                "{scene}",
                scene="scene.yaml",
                files=(("scene.yaml", b"# " + b" " * (32 << 10) + b"\n"),),
            )
        )
    ),
    "deeply_nested": st.integers(400, 100_000).map(
        lambda n: Case(
            "deeply_nested", "{scene}", scene="scene.yaml", files=(("scene.yaml", b"[" * n + b"\n"),)
        )
    ),
    "huge_integer": st.integers(4400, 20_000).map(
        lambda n: Case(
            "huge_integer",
            "{scene}",
            scene="scene.yaml",
            files=(
                (
                    "scene.yaml",
                    (SCENES / "article_a1p0.yaml").read_bytes() + b"\ngravity: " + b"9" * n + b"\n",
                ),
            ),
        )
    ),
    "scene_is_a_directory": st.just(
        Case("scene_is_a_directory", "{scene}", scene="sub", files=(("sub", b"<dir>"),))
    ),
    "scene_missing": WORDS.map(lambda w: Case("scene_missing", "{scene}", scene=f"/nonexistent/{w}.yaml")),
    # ---- command-line arguments
    "set_without_equals": st.sampled_from(["drop.radius", "=1.0", " =2"]).map(
        lambda s: Case("set_without_equals", "--set", sets=(s,))
    ),
    "set_through_a_value": st.sampled_from(
        [k for k in SCALAR_NUMERIC if _present(scene_doc("article_a1p0"), k)]
    ).map(lambda k: _set("set_through_a_value", f"{k}.x", "1.0")),
    "set_index_out_of_range": st.tuples(st.sampled_from(LISTS), st.integers(3, 99)).map(
        lambda t: _set("set_index_out_of_range", f"{t[0]}.{t[1]}", "1.0")
    ),
    "set_bad_yaml": st.tuples(
        st.sampled_from(SCALAR_NUMERIC), st.sampled_from(["[1,", "{a", "'open", "a: b: c"])
    ).map(lambda t: _set("set_bad_yaml", t[0], t[1])),
    "bad_limit": st.sampled_from(
        [
            ("foo=1", "--limit"),
            ("particles", "--limit"),
            ("particles=-1", "--limit particles"),
            ("steps=abc", "--limit steps"),
            ("memory_gb=nan", "--limit memory_gb"),
        ]
    ).map(lambda t: Case("bad_limit", t[1], extra=("--limit", t[0]))),
    "out_is_a_file": st.just(
        Case("out_is_a_file", "--out", files=(("afile", b"keep me\n"),), extra=("--out", "{dir}/afile"))
    ),
    "field_unknown_drive": WORDS.map(
        lambda w: Case(
            "field_unknown_drive",
            f"drives.zz{w}",
            command="field",
            files=(("p.csv", b"x,y,z\n0,0,0\n"),),
            extra=("--drive", f"zz{w}", "--points", "{dir}/p.csv"),
        )
    ),
    "points_header_only": st.sampled_from([b"x,y,z\n", b"x,y,z"]).map(
        lambda b: Case(
            "points_header_only",
            "--points",
            command="field",
            files=(("p.csv", b),),
            extra=("--drive", "f1", "--points", "{dir}/p.csv"),
        )
    ),
    "points_a_directory": st.just(
        Case(
            "points_a_directory",
            "--points",
            command="field",
            files=(("pdir", b"<dir>"),),
            extra=("--drive", "f1", "--points", "{dir}/pdir"),
        )
    ),
    "points_outside_box": st.floats(0.07, 10.0).map(
        lambda x: Case(
            "points_outside_box",
            "--points",
            command="field",
            files=(("p.csv", f"x,y,z\n{x!r},0,0\n".encode()),),
            extra=("--drive", "f1", "--points", "{dir}/p.csv"),
        )
    ),
}


@dataclass
class Measured:
    """The largest time and memory a set of refused cases took (for the report)."""

    seconds: float = 0.0
    megabytes: float = 0.0
    cases: int = 0
    classes: set = field(default_factory=set)

    def add(self, cls: str, outcome: Outcome) -> None:
        self.seconds = max(self.seconds, outcome.seconds)
        self.megabytes = max(self.megabytes, outcome.megabytes)
        self.cases += 1
        self.classes.add(cls)
