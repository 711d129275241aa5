"""Writing into a results directory (`--out`): no link followed, one writer at a time.

A results directory may come from someone else. Everything mm_drake writes into it goes
through here: each file and folder below the directory itself is checked not to be a symbolic
link (and files are opened with O_NOFOLLOW), so a link where a file or folder will be written
(claims.md, a *.partial file, figures/, logs/, ...) is refused in one line and nothing is
written outside the directory. The directory itself may be a link: the user named it.

One writer: `writer(root)` holds an exclusive advisory lock (`flock`) on ROOT/run.lock for as
long as it is entered, with the holder's pid written in the file; a second writer (another
process) is refused at once, naming that pid. The kernel drops the lock when its process dies,
so the file a killed run leaves behind blocks nothing. Within one process the lock is
re-entrant (run_experiment inside `mm-drake run` inside the claims and figures it writes).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import pathlib

LOCK_NAME = "run.lock"


class ResultsError(RuntimeError):
    """The results directory cannot be used as asked (e.g. --resume with another config, a
    link where a file will be written, another writer at work)."""


def refuse_links(root, path) -> pathlib.Path:
    """`path` (inside `root`) when neither it nor a folder between it and root is a symbolic
    link; else ResultsError naming the link. Returns the path."""
    root, path = pathlib.Path(root), pathlib.Path(path)
    try:
        parts = path.relative_to(root).parts
    except ValueError:
        raise ResultsError(f"--out: {path} is not inside {root}") from None
    where = root
    for part in parts:
        where = where / part
        if where.is_symlink():
            raise ResultsError(
                f"--out: {where} is a symbolic link (to {os.readlink(where)}): mm-drake writes "
                "nothing through a link; remove it, or use another --out directory"
            )
    return path


def make_folder(root, folder) -> pathlib.Path:
    """Creates `folder` inside `root` (and the folders between), none of them a link."""
    root, folder = pathlib.Path(root), pathlib.Path(folder)
    refuse_links(root, folder)
    folder.mkdir(parents=True, exist_ok=True)
    return refuse_links(root, folder)


def open_for_writing(root, path, mode: str = "wb", newline=None):
    """The file `path` inside `root` opened for writing ('wb': created or emptied; 'a':
    appended as text; 'r+b': updated in place; 'lock': created or kept, read and written)
    without following a link."""
    refuse_links(root, path)
    flags = {
        "wb": os.O_WRONLY | os.O_CREAT | os.O_TRUNC,
        "a": os.O_WRONLY | os.O_CREAT | os.O_APPEND,
        "r+b": os.O_RDWR,
        "lock": os.O_RDWR | os.O_CREAT,  # read and written, never emptied on opening
    }[mode]
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW, 0o644)
    except OSError as error:
        if error.errno == errno.ELOOP:  # made a link since the check
            raise ResultsError(
                f"--out: {path} is a symbolic link: mm-drake writes nothing through a link"
            ) from None
        raise
    if mode == "lock":
        return os.fdopen(fd, "r+b")
    if "b" in mode:
        return os.fdopen(fd, mode)
    return os.fdopen(fd, mode, newline=newline)


def refuse_links_in(root, folder) -> None:
    """`folder` (inside root) and every entry in it are not links (a folder about to be
    written into, e.g. figures/)."""
    refuse_links(root, folder)
    folder = pathlib.Path(folder)
    if folder.is_dir():
        for entry in sorted(folder.iterdir()):
            refuse_links(root, entry)


# ---------------------------------------------------------------- one writer

_HELD: dict = {}  # resolved root -> [open lock file, depth]


@contextlib.contextmanager
def writer(root):
    """Holds ROOT/run.lock (creating ROOT) while entered; ResultsError at once, naming the
    holder's pid, when another process holds it."""
    root = pathlib.Path(root)
    key = str(root.resolve())
    if key in _HELD:
        _HELD[key][1] += 1
    else:
        if root.exists() and not root.is_dir():
            raise ResultsError(f"--out: {root} is a file, not a directory")
        root.mkdir(parents=True, exist_ok=True)
        handle = open_for_writing(root, root / LOCK_NAME, "lock")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read(32).decode(errors="replace").strip() or "unknown"
            handle.close()
            raise ResultsError(
                f"--out: {root} is being written by another mm-drake run (pid {holder}, which "
                f"holds {root / LOCK_NAME}); wait for it to finish, or use another --out"
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n".encode())
        handle.flush()
        _HELD[key] = [handle, 1]
    try:
        yield
    finally:
        _HELD[key][1] -= 1
        if not _HELD[key][1]:
            _HELD.pop(key)[0].close()  # closing the file releases the lock
