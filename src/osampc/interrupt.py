"""Ctrl-C (SIGINT) and SIGTERM for the command line (issue 14, docs/decisions.md "Nothing
half-written").

cli.main runs every command inside SignalGuard(): either signal raises Interrupted at once
(during an import, once the import is done), which main reports in one line with exit code
128 + the signal number (130, 143), never a traceback. `osampc run` nests a SignalGuard(defer=True): the signal is only recorded, the
simulation loop asks stop_requested() after each chunk and stops at that boundary, so the
ticks done so far are logged whole and summarised; a second signal raises at once.
"""

from __future__ import annotations

import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
RETRY_S = 0.01  # how often a signal that arrived during an import is tried again [s]
# The import system's frames: an exception raised in them (while a module, often a C
# extension, initialises) leaves the module half made. Python then reports an ImportError,
# not the signal, and a half-initialised extension can abort the interpreter at exit.
_IMPORT_FRAMES = ("<frozen importlib._bootstrap>", "<frozen importlib._bootstrap_external>")


def _in_import(frame) -> bool:
    while frame is not None:
        if frame.f_code.co_filename in _IMPORT_FRAMES:
            return True
        frame = frame.f_back
    return False


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal. A KeyboardInterrupt, so that no `except Exception` in
    between swallows it and the code that already stops cleanly on Ctrl-C (campaign's
    chunks) does so on SIGTERM too."""

    def __init__(self, signum: int, message: str | None = None):
        self.signum = signum
        self.signal_name = signal.Signals(signum).name
        super().__init__(message or f"interrupted by {self.signal_name}")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum  # the shell's convention: 130 for SIGINT, 143 for SIGTERM


class SignalGuard:
    """Context manager: SIGINT and SIGTERM raise Interrupted, or (defer=True) are recorded
    for stop_requested(). The previous handlers come back on exit. Outside the main thread
    (where Python cannot install handlers) it does nothing."""

    def __init__(self, defer: bool = False):
        self.defer = defer
        self.pending: int | None = None
        self._retry: int | None = None
        self._previous: dict[int, object] = {}

    def _handle(self, signum, frame):
        if self.defer and self.pending is None:
            self.pending = signum
            return
        if _in_import(frame):
            # raised once the import is done: asked again every RETRY_S until the import
            # system's frames are gone
            self._retry = signum
            signal.setitimer(signal.ITIMER_REAL, RETRY_S)
            return
        raise Interrupted(signum)

    def _again(self, _signum, frame):
        if self._retry is not None:
            self._handle(self._retry, frame)

    def stop_requested(self) -> bool:
        return self.pending is not None

    def __enter__(self) -> "SignalGuard":
        if threading.current_thread() is threading.main_thread():
            for s in SIGNALS:
                self._previous[s] = signal.signal(s, self._handle)
            self._previous[signal.SIGALRM] = signal.signal(signal.SIGALRM, self._again)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        self._previous.clear()


def worker_signals() -> None:
    """Initializer of forked worker processes: SIGINT ignored (the terminal sends it to the
    whole process group; the parent decides), SIGTERM the default (the pool's terminate()),
    so that no worker prints a traceback of its own."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
