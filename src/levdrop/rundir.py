"""The run directory of ``levdrop run``: one owner, one identity, and bookkeeping that a kill
at any instant cannot break (``RunDirectory``; README, "What levdrop guarantees").

Files in DIR (the ``--out`` of ``levdrop run``):

* ``.levdrop.lock``: locked (``fcntl.flock``, exclusive, non-blocking) for the whole run; a
  second run into DIR is refused with one line naming it and the holder (pid, host, start)
  written in it.  The kernel releases the lock when its process ends, however it ends
  (SIGKILL included), so a lock is never stale; the file itself is never removed (removing a
  lock file lets two processes lock two different files).  ``fcntl.flock`` rather than the
  ``filelock`` package: on POSIX filelock's UnixFileLock is this same call, and the standard
  library keeps the holder's details in the file under our control.
* ``run.json``: the scene's identity, written at the start: the SHA-256 of its canonical form
  (``canonical_scene``: every resolved value of the validated scene, defaults filled in,
  as JSON with sorted keys; the file name it came from is not part of it) and that form.
* ``series.journal``: the series rows, 8-byte floats (little-endian) after a one-line JSON
  header (columns, which are integers, the scene's hash); appended and fsync'ed up to the
  current row just before each snapshot is written.
* ``snapshots/snap_NNNNNN.npz``: the state (``fluid.run``) plus ``n_rows`` (the rows of the
  series up to this state), ``scene_sha256`` and ``scene`` (the canonical JSON); written to a
  temporary file, fsync'ed and renamed into place (``io.atomic_path(durable=True)``).
* ``timeseries.partial.csv``: a readable copy of the series up to the last snapshot (not
  read back by ``--resume``).
* ``timeseries.csv`` then ``metrics.json``, at the end; ``metrics.json`` present = complete.
* ``stopped.json``: a run that could not go on (``fluid.run``).

Why no kill loses data: a snapshot that claims n_rows rows is renamed into place only after
those rows are in the journal; ``--resume`` takes the newest snapshot and the first n_rows
rows of the journal (truncating what came after).  So the snapshot and the series can never
disagree: the state and the rows up to it come from one instant.  A fresh start clears in
an order that leaves a resumable directory at every instant: ``metrics.json`` first (so it
never looks complete), then ``run.json``, the snapshots newest first, the journal.  A failed
write (disk full) leaves the previous complete file (atomic rename) and a journal cut back
to its last whole row.

``LEVDROP_FAULT=POINT:N[:enospc|stop]`` (for the fault tests): at the N-th pass (``*``: every
pass) of the named point the process kills itself with SIGKILL (``enospc``: the write there fails with ENOSPC;
``stop``: it stops itself with SIGSTOP until SIGCONT).  Points, in
the order a run passes them: ``locked``, ``cleared`` (old outputs removed, nothing new yet),
``journal_write`` (inside the journal's append), ``journal`` (rows appended, snapshot not
written), ``snapshot_tmp`` (snapshot in its temporary file), ``snapshot`` (renamed into
place, the partial series not updated), ``partial``, ``interval`` (after each coupling
interval, ``fluid.run``), ``series`` (timeseries.csv written, metrics.json not) and
``complete`` (metrics.json written, the journal not yet removed).
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import hashlib
import json
import os
import signal
import socket
import time
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Sequence

import numpy as np

from . import __version__, io
from .errors import DamagedFile, RunDirectoryBusy
from .scene import Scene, SceneError, short

if TYPE_CHECKING:  # pandas is imported where the series is written: a refusal needs none
    import pandas as pd

LOCK = ".levdrop.lock"
IDENTITY = "run.json"
JOURNAL = "series.journal"
PARTIAL = "timeseries.partial.csv"
SERIES = "timeseries.csv"
METRICS = "metrics.json"
STOPPED = "stopped.json"
SNAPSHOTS = "snapshots"
JOURNAL_MAGIC = b"LEVDROP-SERIES 1 "
FAULT_ENV = "LEVDROP_FAULT"


# ------------------------------------------------------------------------------ fault hook
_fault_passes: dict[str, int] = {}


def fault_point(name: str, path: str | Path = "") -> None:
    """A named instant of the run (module docstring); a no-op unless LEVDROP_FAULT names it."""
    spec = os.environ.get(FAULT_ENV)
    if not spec:
        return
    point, _, rest = spec.partition(":")
    if point != name:
        return
    count, _, action = rest.partition(":")
    _fault_passes[name] = _fault_passes.get(name, 0) + 1
    if count != "*" and _fault_passes[name] != int(count or 1):
        return
    if action == "enospc":
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path) or None)
    if action == "stop":  # wait, stopped, until SIGCONT (a second run can meet the held lock)
        os.kill(os.getpid(), signal.SIGSTOP)
        return
    os.kill(os.getpid(), signal.SIGKILL)


# ------------------------------------------------------------------------------ identity
def canonical_scene(scene: Scene) -> dict:
    """Every resolved value of the scene as plain JSON types (the file name left out)."""
    doc = dataclasses.asdict(scene)
    doc.pop("source", None)
    doc["effects"] = sorted(doc["effects"])
    return json.loads(json.dumps(doc, sort_keys=True))


def scene_hash(canonical: dict) -> str:
    return hashlib.sha256(json.dumps(canonical, sort_keys=True).encode()).hexdigest()


def _flatten(node: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(node, dict):
        out: dict[str, Any] = {}
        for k, v in node.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(node, list):
        out = {}
        for i, v in enumerate(node):
            out.update(_flatten(v, f"{prefix}.{i}"))
        return out
    return {prefix: node}


def scene_differences(before: dict, after: dict) -> list[tuple[str, Any, Any]]:
    """(dotted key, value before, value after) of every scene key that differs."""
    a, b = _flatten(before), _flatten(after)
    missing = object()
    keys = sorted(set(a) | set(b))
    return [(k, a.get(k, missing), b.get(k, missing)) for k in keys if a.get(k, missing) != b.get(k, missing)]


# scene keys that change what a run writes, never its numbers: a snapshot is taken between
# coupling intervals and only reads the state (``fluid.run``), so a run's series is the same
# byte for byte whatever its snapshot interval (tests/test_run.py)
OUTPUT_ONLY_KEYS = ("numerics.snapshot_interval",)


def same_computation(a: Scene, b: Scene) -> bool:
    """True when runs of the scenes ``a`` and ``b`` compute the same numbers: their resolved
    values (``canonical_scene``) are equal in every key but OUTPUT_ONLY_KEYS (the pipeline runs
    such a pair once, workflow/rules/accuracy.smk)."""
    differing = {k for k, _, _ in scene_differences(canonical_scene(a), canonical_scene(b))}
    return differing <= set(OUTPUT_ONLY_KEYS)


def _differs(differences: list[tuple[str, Any, Any]], where: str) -> SceneError:
    """The refusal of a resume with another scene: the keys that differ, the first one's values."""
    keys = [k for k, _, _ in differences] or ["scene"]
    shown = ", ".join(keys[:4]) + (f" and {len(keys) - 4} more" if len(keys) > 4 else "")
    detail = ""
    if differences:
        k, was, now = differences[0]
        detail = f" ({k}: {_show(was)} there, {_show(now)} now)"
    return SceneError(
        shown,
        f"differ{'s' if len(keys) == 1 else ''} from the scene the run in {where} started with{detail}; "
        "--resume continues the same scene only: resume with that scene, or run it afresh without "
        "--resume or into another --out",
    )


def _show(value: Any) -> str:
    return short(value) if isinstance(value, (int, float, str, bool, type(None))) else "absent"


# ------------------------------------------------------------------------------ journal
class SeriesJournal:
    """The series rows as 8-byte floats after a JSON header line (module docstring)."""

    def __init__(self, path: Path, columns: Sequence[str]):
        self.path = path
        self.columns = list(columns)
        self.record = 8 * len(self.columns)

    def create(self, scene_sha256: str, first_row: dict) -> None:
        ints = [
            c
            for c in self.columns
            if isinstance(first_row[c], (int, np.integer)) and not isinstance(first_row[c], (bool, np.bool_))
        ]
        head = json.dumps({"columns": self.columns, "integer": ints, "scene_sha256": scene_sha256})
        with io.atomic_path(self.path, durable=True) as tmp:
            tmp.write_bytes(JOURNAL_MAGIC + head.encode() + b"\n")

    def _header(self) -> tuple[dict, int]:
        try:
            with open(self.path, "rb") as fh:
                line = fh.readline(1 << 16)
        except FileNotFoundError:
            raise DamagedFile(
                self.path, "missing: the series of the run's snapshots is lost; run afresh without --resume"
            ) from None
        if not line.startswith(JOURNAL_MAGIC) or not line.endswith(b"\n"):
            raise DamagedFile(self.path, "is not a levdrop series journal; run afresh without --resume")
        try:
            head = json.loads(line[len(JOURNAL_MAGIC) :])
        except ValueError:
            raise DamagedFile(self.path, "has a damaged header; run afresh without --resume") from None
        return head, len(line)

    def rows(self, n_rows: int, scene_sha256: str) -> list[dict]:
        """The first ``n_rows`` rows, as the run made them (integers as int)."""
        head, start = self._header()
        if head.get("scene_sha256") != scene_sha256 or head.get("columns") != self.columns:
            raise DamagedFile(
                self.path, "belongs to another run than the last snapshot; run afresh without --resume"
            )
        size = self.path.stat().st_size
        have = (size - start) // self.record
        if have < n_rows:
            raise DamagedFile(
                self.path,
                f"holds {have} rows but the last snapshot needs {n_rows}; delete that snapshot to resume "
                "from the one before, or run afresh without --resume",
            )
        with open(self.path, "rb") as fh:
            fh.seek(start)
            data = np.frombuffer(fh.read(n_rows * self.record), dtype="<f8").reshape(
                n_rows, len(self.columns)
            )
        ints = set(head.get("integer", []))
        return [
            {c: (int(v) if c in ints else float(v)) for c, v in zip(self.columns, values)} for values in data
        ]

    def keep(self, n_rows: int) -> None:
        """Cut the journal back to its first ``n_rows`` rows (a resume drops what came after)."""
        _, start = self._header()
        os.truncate(self.path, start + n_rows * self.record)

    def append(self, rows: list[dict], n_before: int) -> None:
        """Append ``rows`` to a journal holding ``n_before`` rows; fsync'ed.  On a failed write the
        journal is cut back to its ``n_before`` whole rows (nothing half-written)."""
        if not rows:
            return
        _, start = self._header()
        data = np.array([[row[c] for c in self.columns] for row in rows], dtype="<f8").tobytes()
        fd = os.open(self.path, os.O_WRONLY)
        try:
            os.lseek(fd, start + n_before * self.record, os.SEEK_SET)
            try:
                fault_point("journal_write", self.path)
                view = memoryview(data)
                while view:
                    view = view[os.write(fd, view) :]
                os.fsync(fd)
            except OSError as err:
                os.ftruncate(fd, start + n_before * self.record)
                raise io.named_os_error(err, self.path) from err
        finally:
            os.close(fd)


# ------------------------------------------------------------------------------ snapshots
SNAPSHOT_READ_ERRORS = (zipfile.BadZipFile, EOFError, zlib.error, ValueError, KeyError, OSError)


def read_snapshot(path: Path) -> dict[str, np.ndarray]:
    """All arrays of a snapshot, or DamagedFile (truncated, empty, not an archive)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except SNAPSHOT_READ_ERRORS as err:
        raise DamagedFile(
            path,
            f"damaged snapshot ({type(err).__name__}: {short(str(err))}); delete it to resume from the "
            "snapshot before it, or run afresh without --resume",
        ) from None


@dataclass
class ResumePoint:
    """Where a resumed run starts: the newest snapshot's arrays and the rows up to it."""

    path: Path
    arrays: dict[str, np.ndarray]
    rows: list[dict]


# ------------------------------------------------------------------------------ directory
class RunDirectory:
    """The --out directory of one run (module docstring).  Use ``check_target`` (no writes),
    then ``with rd.locked():`` around ``resume_point`` / ``start_fresh`` / ``start_resumed``,
    the snapshots and ``finish``."""

    def __init__(self, path: str | Path, scene: Scene, columns: Sequence[str]):
        self.path = Path(path)
        self.scene = scene
        self.canonical = canonical_scene(scene)
        self.sha256 = scene_hash(self.canonical)
        self.scene_json = json.dumps(self.canonical, sort_keys=True)
        self.columns = list(columns)
        self.snapshots = self.path / SNAPSHOTS
        self.journal = SeriesJournal(self.path / JOURNAL, self.columns)
        self._journal_rows: int | None = None  # rows in the journal; None: no journal yet
        self._lock_fd: int | None = None
        _fault_passes.clear()  # LEVDROP_FAULT counts the passes of this run

    # ---------------------------------------------------------------- checks, no writes
    def check_target(self) -> None:
        """--out must be (or become) a writable directory: refused before anything is written."""
        check_writable(self.path, "dir")

    # ---------------------------------------------------------------- lock
    @contextlib.contextmanager
    def locked(self) -> Iterator["RunDirectory"]:
        """Hold the directory's lock (created with the directory if needed) for the block."""
        lock = self.path / LOCK
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            raise io.named_os_error(err, lock) from err
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 300, 0).decode(errors="replace").strip() or "a process"
            os.close(fd)
            raise RunDirectoryBusy(
                lock,
                f"the run directory is locked by another levdrop run ({holder}); wait for it to end "
                "or choose another --out",
            ) from None
        try:
            try:
                os.ftruncate(fd, 0)
                stamp = time.strftime("%Y-%m-%d %H:%M:%S")
                os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()} since {stamp}\n".encode(), 0)
            except OSError as err:
                raise io.named_os_error(err, lock) from err
            self._lock_fd = fd
            fault_point("locked", lock)
            yield self
        finally:
            self._lock_fd = None
            os.close(fd)  # releases the flock

    # ---------------------------------------------------------------- state on disk
    def complete(self) -> dict | None:
        """The metrics of a finished run of this scene, None if the run is not finished; a
        finished run of another scene is refused (SceneError naming the keys)."""
        metrics = self.path / METRICS
        if not metrics.exists():
            return None
        ident = self.path / IDENTITY
        try:
            saved = io.read_json(ident)
        except FileNotFoundError:
            raise SceneError(
                "--resume",
                f"{self.path} holds a finished run without {IDENTITY} (an older levdrop): nothing to resume",
            ) from None
        except ValueError:
            raise DamagedFile(ident, "is not valid JSON; run afresh without --resume") from None
        if saved.get("scene_sha256") != self.sha256:
            raise _differs(scene_differences(saved.get("scene", {}), self.canonical), str(self.path))
        try:
            return io.read_json(metrics)
        except ValueError:
            raise DamagedFile(metrics, "is not valid JSON; run afresh without --resume") from None

    def tidy_complete(self) -> None:
        """A finished run resumed: remove what a kill after metrics.json may have left (the
        journal, the partial series, temporaries)."""
        self._remove(self.path / PARTIAL)
        self._remove(self.path / JOURNAL)
        self._remove_temporaries()

    def check_resumable(self) -> None:
        """The checks of a resume (identity, readable snapshot and journal) before the lock is
        taken, so that a refused --resume touches nothing, not even the lock file.  They are
        made again under the lock (``complete``, ``resume_point``)."""
        if self.path.is_dir() and self.complete() is None:
            self.resume_point()

    def resume_point(self) -> ResumePoint | None:
        """The newest snapshot and the series up to it; None if there is no snapshot (nothing
        to lose: the run starts afresh).  Reads only."""
        files = sorted(self.snapshots.glob("snap_*.npz")) if self.snapshots.is_dir() else []
        if not files:
            return None
        last = files[-1]
        arrays = read_snapshot(last)
        if "scene_sha256" not in arrays or "n_rows" not in arrays:
            raise SceneError(
                "--resume",
                f"{last} was written by an older levdrop (no scene identity): run afresh without --resume",
            )
        if str(arrays["scene_sha256"]) != self.sha256:
            before = json.loads(str(arrays["scene"]))
            raise _differs(scene_differences(before, self.canonical), str(self.path))
        n_rows = int(arrays["n_rows"])
        rows = self.journal.rows(n_rows, self.sha256)
        return ResumePoint(last, arrays, rows)

    # ---------------------------------------------------------------- starting
    def _remove(self, path: Path) -> None:
        try:
            path.unlink(missing_ok=True)
        except OSError as err:
            raise io.named_os_error(err, path) from err

    def _remove_temporaries(self) -> None:
        """Temporaries of writes a kill interrupted (``io.atomic_path`` names them .NAME.*)."""
        names = (IDENTITY, JOURNAL, PARTIAL, SERIES, METRICS, STOPPED)
        for f in self.path.glob(".*"):
            if any(f.name.startswith(f".{n}.") for n in names):
                self._remove(f)
        if self.snapshots.is_dir():
            for f in self.snapshots.glob(".snap_*"):
                self._remove(f)

    def _write_identity(self, resumed_from: Path | None) -> None:
        io.write_json(
            self.path / IDENTITY,
            {
                "scene_sha256": self.sha256,
                "scene": self.canonical,
                "levdrop_version": __version__,
                "started": time.strftime("%Y-%m-%d %H:%M:%S"),
                "resumed_from": None if resumed_from is None else str(resumed_from.name),
            },
        )

    def start_fresh(self) -> None:
        """Clear an earlier run's files (in the order of the module docstring), then write the
        identity.  Files that are not levdrop's are left alone."""
        for name in (METRICS, SERIES, STOPPED, IDENTITY):
            self._remove(self.path / name)
        if self.snapshots.is_dir():
            for f in sorted(self.snapshots.glob("snap_*.npz"), reverse=True):
                self._remove(f)
        self._remove(self.path / JOURNAL)
        self._remove(self.path / PARTIAL)
        self._remove_temporaries()
        fault_point("cleared", self.path)
        self._write_identity(None)
        self._journal_rows = None

    def start_resumed(self, point: ResumePoint) -> None:
        """Continue from ``point``: the journal cut back to its rows, stale outputs removed."""
        for name in (SERIES, STOPPED):
            self._remove(self.path / name)
        self._remove_temporaries()
        try:
            self.journal.keep(len(point.rows))
        except OSError as err:
            raise io.named_os_error(err, self.journal.path) from err
        self._journal_rows = len(point.rows)
        self._write_identity(point.path)

    # ---------------------------------------------------------------- while running
    def snapshot(self, step: int, arrays: dict[str, np.ndarray], rows: list[dict]) -> Path:
        """Journal the rows up to now, then write the snapshot that claims them, then the
        readable partial series.  Returns the snapshot's path."""
        import pandas as pd

        if self._journal_rows is None:
            self.journal.create(self.sha256, rows[0])
            self._journal_rows = 0
        self.journal.append(rows[self._journal_rows :], self._journal_rows)
        self._journal_rows = len(rows)
        fault_point("journal", self.journal.path)
        path = self.snapshots / f"snap_{step:06d}.npz"
        with io.atomic_path(path, suffix=".npz", durable=True) as tmp:
            with open(tmp, "wb") as fh:
                np.savez_compressed(
                    fh, **arrays, n_rows=np.int64(len(rows)), scene_sha256=self.sha256, scene=self.scene_json
                )
            fault_point("snapshot_tmp", path)
        fault_point("snapshot", path)
        io.write_csv(self.path / PARTIAL, pd.DataFrame(rows, columns=self.columns))
        fault_point("partial", self.path / PARTIAL)
        return path

    def stopped(self, record: dict) -> None:
        io.write_json(self.path / STOPPED, record)

    def finish(self, frame: pd.DataFrame, metrics: dict) -> None:
        """The finished run's outputs: timeseries.csv, then metrics.json (= complete), then the
        journal and the partial series are removed."""
        io.write_csv(self.path / SERIES, frame)
        fault_point("series", self.path / SERIES)
        io.write_json(self.path / METRICS, metrics)
        fault_point("complete", self.path / METRICS)
        self._remove(self.path / PARTIAL)
        self._remove(self.path / JOURNAL)


def check_writable(path: str | Path, kind: str = "dir", option: str = "--out") -> None:
    """``path`` can be written as a ``kind`` ("dir" or "file"), checked before anything is
    written: SceneError (exit 2) for a path of the wrong kind, OSError naming the nearest
    existing directory (exit 4) for a read-only file system or a directory we may not write."""
    path = Path(path)
    if path.exists():
        if kind == "dir" and not path.is_dir():
            raise SceneError(option, f"{path} is a file, not a directory; choose a directory")
        if kind == "file" and path.is_dir():
            raise SceneError(option, f"{path} is a directory; give the path of a file to write")
    here = path if kind == "dir" else path.parent
    while not here.exists():
        here = here.parent
    if not here.is_dir():
        raise SceneError(option, f"{here} is a file, so {path} cannot be written under it")
    if os.statvfs(here).f_flag & os.ST_RDONLY:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(here))
    if not os.access(here, os.W_OK | os.X_OK):
        raise OSError(errno.EACCES, os.strerror(errno.EACCES), str(here))
