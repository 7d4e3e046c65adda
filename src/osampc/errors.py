"""Exceptions the command line reports in one line, without a traceback (exit code 1).

Every known failure of a run derives from OsampcError, so that cli.main catches one type:
the C library missing or mismatched, the C core rejecting the parameters (params.ParamsError),
the simulator failing (simulate.SimulationError), an unknown controller name.
"""

from __future__ import annotations


class OsampcError(Exception):
    """A failure with a message that says it all."""


class UnknownControllerError(OsampcError, ValueError):
    """A controller name that is not in the registry (osampc.controllers)."""


class ControllerUnavailableError(OsampcError):
    """A controller of the registry that cannot run here (e.g. an optional package missing)."""


class NativeLibraryError(OsampcError, RuntimeError):
    """The C library (libosampc_c) cannot be loaded or does not match the binding."""


def load_native():
    """osampc._native, the binding of the C library; NativeLibraryError if it cannot load.

    The binding raises its own RuntimeError at import time when the library is missing or
    its layout does not match; here it becomes the one type the command line reports."""
    try:
        from . import _native  # noqa: PLC0415 (loading the library is the point)
    except OsampcError:
        raise
    except (OSError, RuntimeError) as exc:
        raise NativeLibraryError(str(exc)) from exc
    return _native
