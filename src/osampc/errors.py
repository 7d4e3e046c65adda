"""Exceptions the command line reports in one line, without a traceback (cli.classify:
exit code 2 for InputError and UnknownControllerError, 1 for the others).

Every known failure of a run derives from OsampcError, so that cli.main catches one type:
the C library missing or mismatched, the C core rejecting the parameters (params.ParamsError),
the simulator failing (simulate.SimulationError), an unknown controller name.
"""

from __future__ import annotations

import os


class OsampcError(Exception):
    """A failure with a message that says it all."""


class UnknownControllerError(OsampcError, ValueError):
    """A controller name that is not in the registry (osampc.controllers)."""


class ControllerUnavailableError(OsampcError):
    """A controller of the registry that cannot run here (e.g. an optional package missing)."""


class MissingExtraError(OsampcError, ImportError):
    """A command that needs an optional extra of the package that is not installed."""


def require_extra(what: str, extra: str, *modules: str) -> None:
    """Imports modules; MissingExtraError naming them and the extra that brings them."""
    import importlib  # noqa: PLC0415

    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise MissingExtraError(f"{what} needs {', '.join(modules)} ({exc}): "
                                    f"pip install 'osampc[{extra}]'") from exc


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


class InputError(OsampcError, ValueError):
    """Invalid input of the command line (an argument, an output path): exit code 2.

    The message names the argument, the value and the allowed range or the reason."""


def check_out_dir(path, flag: str = "--out") -> None:
    """Creates the output directory (and its parents) before any work; InputError naming
    flag if it names a file or cannot be created (a read-only place, no permission)."""
    from pathlib import Path  # noqa: PLC0415

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{flag} {p}: exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{flag} {p}: cannot create the directory ({exc.strerror})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {p}: the directory is not writable")


def check_in_dir(path, flag: str) -> None:
    """An input directory that exists; InputError naming flag otherwise."""
    from pathlib import Path  # noqa: PLC0415

    if path is not None and not Path(path).is_dir():
        raise InputError(f"{flag} {path}: no such directory")
