"""A fork server for the kill-and-resume tests (``robust_cases.run_cli_preloaded``).

Started once per test session as ``python tests/cli_server.py``.  It imports what a `levdrop
run` of the MPS drop and of the coupled scene imports, and sets up numba's CPU target, which
the first compiled call would otherwise do in every process (~0.4 s).  Then, for each request
on stdin (one JSON line: args, env, cwd, the stderr file), it forks a child that runs
``levdrop.cli.main(args)`` in that environment and directory, with stdout on /dev/null, and
exits with the status `python -m levdrop.cli` would: main's return value, SystemExit's code,
or 1 after a traceback.  The server answers with two JSON lines: the child's pid as soon as
it is forked (so that a test can kill it), then its exit status as ``os.waitstatus_to_exitcode``
gives it (a negative signal number if killed).  It serves one request at a time and stops at
the end of its stdin.

Nothing here runs a compiled kernel before forking: numba starts its worker threads at the
first parallel call, so each child starts with one thread, like a fresh interpreter.
"""

from __future__ import annotations

import json
import os
import sys
import traceback

from numba.core.registry import cpu_target

import levdrop.cli
import levdrop.commands  # noqa: F401  (the rest of a run's imports, done once here)
import levdrop.coupling  # noqa: F401
import levdrop.fluid.run  # noqa: F401

cpu_target.target_context.refresh()


def _child(request: dict) -> int:
    os.environ.clear()
    os.environ.update(request["env"])
    if request["cwd"] is not None:
        os.chdir(request["cwd"])
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(null, 1)
    os.dup2(os.open(request["err"], os.O_WRONLY | os.O_TRUNC), 2)
    sys.stdin = open(0, closefd=False)
    sys.stdout = open(1, "w", closefd=False)
    sys.stderr = open(2, "w", closefd=False)
    try:
        code = levdrop.cli.main(request["args"])
    except SystemExit as exc:
        code = exc.code
    except BaseException:
        traceback.print_exc()
        code = 1
    if code is None:
        code = 0
    elif not isinstance(code, int):
        print(code, file=sys.stderr)
        code = 1
    return code


def serve() -> None:
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                code = _child(request)
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        print(json.dumps({"pid": pid}), flush=True)
        _, status = os.waitpid(pid, 0)
        print(json.dumps({"status": os.waitstatus_to_exitcode(status)}), flush=True)


if __name__ == "__main__":
    serve()
