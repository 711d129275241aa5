"""How the command stops: SIGTERM raises Interrupted; while trials run, StopAfterTrial lets the
current trial finish on disk first (mm_drake.cli)."""

from __future__ import annotations


class Interrupted(BaseException):
    """Like KeyboardInterrupt, not an Exception: a trial's error handling must not catch it."""


def on_sigterm(signum, frame):
    raise Interrupted()


class StopAfterTrial:
    """The SIGINT / SIGTERM handler while trials run: the first signal asks to stop once the
    current trial is on disk (an exception raised at an arbitrary point inside Drake's Python
    callbacks can surface as an unrelated TypeError from pybind's argument conversion); a
    second one stops at once."""

    def __init__(self):
        self.requested = False

    def __call__(self, signum, frame):
        if self.requested:
            raise Interrupted()
        self.requested = True

    def check(self) -> None:
        if self.requested:
            raise Interrupted()
