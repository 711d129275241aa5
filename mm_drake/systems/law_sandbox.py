"""The process an isolated law runs in (mm_drake.systems.isolated): what it is started with and
what it cannot reach.

Always (any user):
- its own interpreter, started isolated (``python -I -B``: no PYTHON* variables, no user site,
  no current folder on sys.path, no bytecode written);
- a scrubbed environment (SCRUBBED_ENV: no variable of the run's);
- an empty working folder and no descriptor of the run's but its own socket (close_fds);
- stdin from /dev/null, stdout and stderr into a pipe the parent drains and caps.

As root on Linux, where unshare(2) is allowed (`namespaces_available`), before the law's
interpreter starts:
- a network namespace of its own with no interface up: no Dask scheduler, no worker, no
  other host is reachable;
- a mount namespace where /proc, /tmp, /var/tmp, /dev/shm and the run's results folder are
  empty tmpfs mounts (a folder that holds the venv or the package, e.g. a clone in /tmp, has
  each of its other subfolders masked instead: `masks`): no other process's memory, files
  or descriptors, no trial log, no
  config.yaml of the run, no bench secret;
- every capability dropped from its bounding set and no_new_privs set, so it cannot undo the
  mounts or gain privileges again; the parent is made non-dumpable, so it cannot be traced.

What it can still read: files outside the masked folders that its user may read, e.g. the
package's shipped configs (the published parameters). The bench's hidden plants
(mm_drake.experiment.hidden) are why they do not give the plant away.
"""

from __future__ import annotations

import ctypes
import functools
import os
import pathlib
import sys

SCRUBBED_ENV = {"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8", "OMP_NUM_THREADS": "1"}
MASKED = ("/tmp", "/var/tmp", "/dev/shm", "/proc")  # besides the run's results folder

_CLONE_NEWNS, _CLONE_NEWNET = 0x00020000, 0x40000000
_MS_REC, _MS_PRIVATE = 1 << 14, 1 << 18
_PR_SET_DUMPABLE, _PR_CAPBSET_DROP, _PR_SET_NO_NEW_PRIVS = 4, 24, 38
_LAST_CAP = 63


def _libc():
    return ctypes.CDLL(None, use_errno=True)


@functools.cache
def namespaces_available() -> bool:
    """Whether a child can be put in its own network and mount namespaces here (root on Linux
    with unshare allowed): tried once, in a throwaway child."""
    if not sys.platform.startswith("linux") or os.geteuid() != 0:
        return False
    import subprocess

    try:
        done = subprocess.run(
            [sys.executable, "-I", "-c", "0"],
            preexec_fn=functools.partial(_enter, masks(())),
            env=SCRUBBED_ENV,
            cwd="/",
            capture_output=True,
            timeout=60,
        )
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0


def isolation_level() -> str:
    """What an isolated law gets here: 'process+namespaces' or 'process'."""
    return "process+namespaces" if namespaces_available() else "process"


def preexec(masked_paths=()):
    """The function subprocess runs in the child before it executes the law's interpreter
    (None where namespaces are not available)."""
    if not namespaces_available():
        return None
    _libc().prctl(_PR_SET_DUMPABLE, 0, 0, 0, 0)  # the parent: not traceable by the child
    return functools.partial(_enter, masks(masked_paths))


def masks(paths) -> tuple:
    """The folders to mount empty: `paths` and MASKED, except that a folder holding what the
    law's interpreter needs (the venv, the interpreter, this package: e.g. a clone in /tmp) is
    not masked whole but each of its subfolders that holds none of it."""
    import mm_drake

    needed = (sys.prefix, sys.base_prefix, sys.executable, mm_drake.__path__[0])
    keep = {os.path.realpath(p) for p in needed} | {os.path.abspath(p) for p in needed}

    def holds(folder: str) -> bool:  # the folder holds, or lies within, what is needed
        return any(
            k == folder or k.startswith(folder.rstrip("/") + "/") or folder.startswith(k + "/")
            for k in keep
        )

    out = []
    for path in (*(str(pathlib.Path(p).resolve()) for p in paths if p), *MASKED):
        if not os.path.isdir(path):
            continue
        if not holds(path):
            out.append(path)
            continue
        pending = [path]
        while pending:
            folder = pending.pop()
            if any(folder == k or folder.startswith(k + "/") for k in keep):
                continue  # within what is needed: left whole
            with os.scandir(folder) as entries:
                for entry in entries:
                    if entry.is_dir(follow_symlinks=False):
                        (pending if holds(entry.path) else out).append(entry.path)
    return tuple(out)


def _enter(paths) -> None:  # in the child, between fork and exec: no Python objects of note
    libc = _libc()
    if libc.unshare(_CLONE_NEWNS | _CLONE_NEWNET) != 0:
        os._exit(120)
    if libc.mount(b"none", b"/", None, _MS_REC | _MS_PRIVATE, None) != 0:
        os._exit(121)
    for path in paths:
        if libc.mount(b"tmpfs", path.encode(), b"tmpfs", 0, b"size=64m"):
            os._exit(122)
    os.chdir("/proc")  # an empty tmpfs
    for cap in range(_LAST_CAP + 1):
        libc.prctl(_PR_CAPBSET_DROP, cap, 0, 0, 0)
    if libc.prctl(_PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0:
        os._exit(123)
