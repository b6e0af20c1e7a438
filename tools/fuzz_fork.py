"""Fork server of ``tools/fuzz.py``: import the package once, fork one child per case.

Started by ``tools/fuzz.py --isolation fork`` (the default) as ``python tools/fuzz_fork.py``, one server per job.
The server imports every ``spherex_des`` module and ``matplotlib.pyplot`` (what a fresh ``python -m spherex_des``
spends most of its start-up on), stays single-threaded and never runs a case itself, so each child starts from
the same freshly imported state a new interpreter would reach.  The imported objects are frozen out of the
garbage collector's reach (``gc.freeze``) before the first fork, so that a child's collections do not touch,
and copy, the pages it shares with the server (without it a case that fails at once still costs 0.1 s of CPU
in page copies).  It reads one JSON request a line on its standard
input::

    {"cwd": "...", "stdout": "...", "stderr": "...", "argv": [...], "mem_bytes": N, "cpu_s": S}

forks a child, answers the child's process id on a line of its own, waits for it and answers its raw wait
status (``os.waitpid``) on the next line.  The child becomes a session leader (so that the caller can kill its
whole group past the wall limit), sets ``RLIMIT_AS`` and ``RLIMIT_CPU``, changes into ``cwd``, reads
``/dev/null`` and writes ``stdout``/``stderr`` to the named files, calls the CLI's ``main(argv)`` and leaves with
``os._exit`` and its exit code, as ``python -m spherex_des`` would (an exception that escapes prints its
traceback and exits 1).  The subprocess reference (``--isolation process``) stays in ``tools/fuzz.py``; a test
checks that both give each case of a seeded sample the same exit code.
"""

from __future__ import annotations

import contextlib
import faulthandler
import gc
import importlib
import json
import os
import pkgutil
import resource
import sys
import threading
import traceback
from typing import Any, BinaryIO


def preload() -> int:
    """Import every ``spherex_des`` module and the plotting stack; return the number of modules loaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # report imports it lazily; the import is most of its start-up

    import spherex_des

    for info in pkgutil.walk_packages(spherex_des.__path__, "spherex_des."):
        if not info.name.endswith("__main__"):   # running it would start the command line
            importlib.import_module(info.name)
    if threading.active_count() != 1:   # a fork copies only the forking thread: locks held elsewhere would stay held
        raise RuntimeError(f"the fork server must stay single-threaded, it has {threading.active_count()} threads")
    return len(sys.modules)


def _exit_code(exc: SystemExit) -> int:
    """The exit status Python gives an uncaught ``SystemExit``."""
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code
    sys.stderr.write(f"{exc.code}\n")
    return 1


def run_child(request: dict[str, Any], keep_fds: tuple[int, ...] = ()) -> None:
    """In the forked child: limits, folder, files, ``main(argv)``; never returns."""
    code = 1
    try:
        os.setsid()
        mem = int(request["mem_bytes"])
        resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
        cpu = max(1, int(float(request["cpu_s"]) + 0.999))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))   # SIGXCPU past the limit
        os.chdir(request["cwd"])
        for fd, path, flags in ((0, os.devnull, os.O_RDONLY),
                                (1, request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                                (2, request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):
            new = os.open(path, flags, 0o644)
            os.dup2(new, fd)
            os.close(new)
        for fd in keep_fds:   # the server's request and reply pipes are not the case's
            os.close(fd)
        faulthandler.enable()   # as PYTHONFAULTHANDLER=1 does for the subprocess reference
        from spherex_des.cli import main

        code = main(list(request["argv"]))
    except SystemExit as exc:
        code = _exit_code(exc)
    except BaseException:   # what the interpreter would print for an exception escaping the program
        traceback.print_exc()
        code = 1
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(BaseException):   # a full disk or a closed stream: the exit code still goes out
                stream.flush()
        os._exit(code)


def serve(requests: BinaryIO, replies: BinaryIO) -> None:
    """Answer requests until the caller closes the request pipe."""
    keep = (requests.fileno(), replies.fileno())
    for line in requests:
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            run_child(request, keep)
        replies.write(f"{pid}\n".encode())
        replies.flush()
        _, status = os.waitpid(pid, 0)
        replies.write(f"{status}\n".encode())
        replies.flush()


def main() -> int:
    """Preload, say ``ready``, serve on the pipes the caller gave as standard input and output."""
    requests = os.fdopen(os.dup(0), "rb", buffering=0)
    replies = os.fdopen(os.dup(1), "wb", buffering=0)
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)   # nothing the server or a child prints may reach the reply pipe
    os.dup2(2, 1)
    os.close(null)
    loaded = preload()
    # what the imports made goes to the collector's permanent generation: a child's collections do not walk
    # it (each walk would write to, and so copy, every page the child shares with the server)
    gc.collect()
    gc.freeze()
    replies.write(f"ready {loaded}\n".encode())
    serve(requests, replies)
    return 0


if __name__ == "__main__":
    sys.exit(main())
