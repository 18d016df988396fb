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

from dataclasses import dataclass
from typing import Sequence

from design.codegen import Library, build_library, cache_folder, compiler

__all__ = ["Compiled", "compile_functions", "cache_folder", "compiler"]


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
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        gen.add(f)
    built: Library = build_library(gen.dump(), name)
    if built.path is None:
        return Compiled(functions, False, built.detail)
    try:
        loaded = tuple(ca.external(f.name(), str(built.path)) for f in functions)
    except (OSError, RuntimeError) as e:
        return Compiled(functions, False, f"compiling or loading failed: {e}")
    return Compiled(loaded, True, built.detail)
