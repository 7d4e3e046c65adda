"""Generates the C source of the cffi extension osampc._osampc_cffi from the headers.

Run by CMake at build time (root CMakeLists.txt):

    python binding/generate_cffi.py --cc CC [-D OSA_SINGLE] -I core/include ... \
        --header binding/osampc_api.h --out _osampc_cffi.c

The cdef is what the C preprocessor makes of the umbrella header, restricted
to the text of the project's own headers (the C library's headers it pulls in
are dropped; cffi knows size_t, uint64_t, ...), without static inline function
definitions (cffi takes declarations only). Preprocessing leaves no
macros, so the project's integer #defines (OSA_STATUS_*, OSA_SIM_E_*, ...)
are found in the headers and declared as ``#define NAME ...``: cffi then
takes their values from the compiler. The one declaration not in a header is
the entry point of Python controllers, an ``extern "Python"`` function whose
signature is copied from the typedef osa_sim_control_fn.

cffi's API mode compiles the generated source against the same headers, so
every struct layout, enum value and constant the binding sees is the
compiler's.
"""

from __future__ import annotations

import argparse
import re
import subprocess
from pathlib import Path

import cffi

MODULE = "osampc._osampc_cffi"
# The Python controller entry point (simulate.Simulator.set_python_controller).
PYTHON_CONTROL = "osa_python_control"
CONTROL_FN_TYPEDEF = "osa_sim_control_fn"

_LINE_MARKER = re.compile(r'^# (\d+) "(.*)"')
_DEFINE = re.compile(r"^\s*#\s*define\s+([A-Z][A-Z0-9_]*)\s", re.MULTILINE)
# An integer constant expression: numbers with integer suffixes, other such names, operators.
_INTEGER_BODY = re.compile(r"^[\s()0-9A-Z_uUlL+\-*<>|&~]+$")


def preprocess(cc: str, header: Path, includes: list[Path], defines: list[str],
               extra: list[str]) -> str:
    args = [cc, "-E", *extra, *(f"-D{d}" for d in defines), *(f"-I{i}" for i in includes),
            str(header)]
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def own_declarations(text: str, roots: list[Path]) -> tuple[str, list[Path]]:
    """The preprocessed lines that come from files under roots, and those files."""
    keep, files, current_is_ours = [], [], False
    for line in text.splitlines():
        m = _LINE_MARKER.match(line)
        if m:
            path = Path(m.group(2)).resolve()
            current_is_ours = any(path.is_relative_to(r) for r in roots)
            if current_is_ours and path not in files:
                files.append(path)
            continue
        if current_is_ours and line.strip():
            keep.append(line)
    return "\n".join(keep) + "\n", files


_STATIC_INLINE = re.compile(r"\bstatic\s+(?:__)?inline(?:__)?\b")


def drop_inline_definitions(decls: str) -> str:
    """Removes static inline function definitions (helpers with a body, e.g. an angle
    wrap): cffi's cdef takes declarations only, and Python does not call them."""
    out, pos = [], 0
    for m in _STATIC_INLINE.finditer(decls):
        if m.start() < pos:
            continue
        out.append(decls[pos:m.start()])
        depth, k = 0, decls.index("{", m.end())
        while True:
            depth += {"{": 1, "}": -1}.get(decls[k], 0)
            k += 1
            if depth == 0:
                break
        pos = k
    out.append(decls[pos:])
    return "".join(out)


def integer_macros(cc: str, header: Path, includes: list[Path], defines: list[str],
                   extra: list[str], files: list[Path]) -> list[str]:
    """Names #defined in files whose value, as the compiler sees it, is an integer expression."""
    names = []
    for f in files:
        for name in _DEFINE.findall(f.read_text(encoding="utf-8")):
            if name not in names:
                names.append(name)
    bodies = {}
    for line in preprocess(cc, header, includes, defines, ["-dM", *extra]).splitlines():
        parts = line.split(None, 2)
        if len(parts) == 3 and parts[0] == "#define" and "(" not in parts[1]:
            bodies[parts[1]] = parts[2]
    return [n for n in names if n in bodies and _INTEGER_BODY.match(bodies[n])]


def python_callback_declaration(ffi: cffi.FFI) -> str:
    """extern "Python" declaration with the signature of osa_sim_control_fn."""
    fn = ffi.typeof(CONTROL_FN_TYPEDEF)
    args = ", ".join(ffi.getctype(a) for a in fn.args)
    return f'extern "Python" {ffi.getctype(fn.result)} {PYTHON_CONTROL}({args});\n'


def build_ffi(cc: str, header: Path, includes: list[Path], defines: list[str],
              extra: list[str]) -> tuple[cffi.FFI, str]:
    roots = [i.resolve() for i in includes] + [header.resolve().parent]
    decls, files = own_declarations(preprocess(cc, header, includes, defines, extra), roots)
    decls = drop_inline_definitions(decls)
    macros = integer_macros(cc, header, includes, defines, extra, files)
    cdef = decls + "".join(f"#define {name} ...\n" for name in macros)
    if CONTROL_FN_TYPEDEF in decls:  # always, for the project's headers
        probe = cffi.FFI()
        probe.cdef(decls)
        cdef += python_callback_declaration(probe)
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    prelude = "".join(f"#define {d}\n" for d in defines)
    ffi.set_source(MODULE, f'{prelude}#include "{header.name}"\n')
    return ffi, cdef


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cc", required=True, help="the C compiler (its preprocessor is used)")
    ap.add_argument("--header", required=True, type=Path, help="the umbrella header")
    ap.add_argument("-I", dest="includes", action="append", type=Path, default=[])
    ap.add_argument("-D", dest="defines", action="append", default=[])
    ap.add_argument("--out", required=True, type=Path, help="the C source to write")
    ap.add_argument("--cdef-out", type=Path, help="also write the cdef here (for reading)")
    a = ap.parse_args()
    ffi, cdef = build_ffi(a.cc, a.header, a.includes, a.defines, [])
    ffi.emit_c_code(str(a.out))
    if a.cdef_out:
        a.cdef_out.write_text(cdef, encoding="utf-8")


if __name__ == "__main__":
    main()
