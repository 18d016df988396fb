"""The traced horizon functions compiled to C, cached on disk; CasADi's virtual machine when that is not possible.

CasADi evaluates a traced function in its virtual machine; the same
function generated as C (``casadi.CodeGenerator``) and compiled with the
system C compiler evaluates the synthesis horizon about four to nine times
faster (``benchmarks/synthesis.py``, whole syntheses compiled against
``compile=False``). :func:`compile_functions` generates one C
file for a set of functions, names the shared library after the SHA-256 of
the generated source (so a changed loop can never load a stale library),
compiles it once into the cache folder (``$DOBSMC_CACHE``, else
``$XDG_CACHE_HOME/dobsmc``, else ``~/.cache/dobsmc``; written under a
temporary name and renamed) and loads it with ``casadi.external``. Without a
C compiler (``$CC``, ``cc``, ``gcc``, ``clang``), or when compiling or
loading fails, it returns the functions unchanged: the same numbers,
evaluated more slowly, and :class:`Compiled` says why.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

__all__ = ["Compiled", "compile_functions", "cache_folder", "compiler"]

_FLAGS = ("-O2", "-fPIC", "-shared")


def cache_folder() -> Path:
    """The folder of the compiled libraries (see the module docstring)."""
    if os.environ.get("DOBSMC_CACHE"):
        return Path(os.environ["DOBSMC_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dobsmc"


def compiler() -> str | None:
    """The C compiler used: ``$CC`` or the first of ``cc``, ``gcc``, ``clang`` on the path; None if none."""
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass(frozen=True)
class Compiled:
    """Functions as evaluated: compiled, or CasADi's virtual machine and why.

    Attributes
    ----------
    functions : tuple of casadi.Function
        In the order given.
    compiled : bool
    detail : str
        The library's path, or why the functions were not compiled.
    """

    functions: tuple
    compiled: bool
    detail: str


def compile_functions(functions: Sequence, name: str, *, enabled: bool = True) -> Compiled:
    """``functions`` compiled into one cached shared library (see the module docstring).

    Parameters
    ----------
    functions : sequence of casadi.Function
        Distinct names.
    name : str
        A prefix for the library's name.
    enabled : bool
        False: return the functions unchanged (``detail`` says so).

    Returns
    -------
    Compiled
    """
    import casadi as ca

    functions = tuple(functions)
    if not enabled:
        return Compiled(functions, False, "compilation disabled")
    cc = compiler()
    if cc is None:
        return Compiled(functions, False, "no C compiler found ($CC, cc, gcc, clang)")
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        gen.add(f)
    source = gen.dump()
    digest = hashlib.sha256((source + " ".join(_FLAGS)).encode()).hexdigest()[:20]
    folder = cache_folder()
    library = folder / f"{name}-{digest}.so"
    try:
        if not library.exists():
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=folder) as tmp:
                c_file = Path(tmp) / f"{name}.c"
                c_file.write_text(source)
                out = Path(tmp) / library.name
                done = subprocess.run([cc, *_FLAGS, str(c_file), "-o", str(out), "-lm"], capture_output=True,
                                      text=True, timeout=300)
                if done.returncode != 0:
                    first = (done.stderr.strip().splitlines() or ["no message"])[0]
                    return Compiled(functions, False, f"the C compiler failed: {first}")
                os.replace(out, library)
        loaded = tuple(ca.external(f.name(), str(library)) for f in functions)
    except (OSError, RuntimeError, subprocess.SubprocessError) as e:
        return Compiled(functions, False, f"compiling or loading failed: {e}")
    return Compiled(loaded, True, str(library))
