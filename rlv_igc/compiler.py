"""Generated C compiled once into a per-user cache (a base module: any layer may use it).

Two layers compile casadi-generated C: the truth model of the closed loop
(:mod:`rlv_igc.simulation.codegen`) and the derivatives of the guidance's
Newton re-solve (:mod:`rlv_igc.gpm.newton`). Both go through
:func:`compile_library`: the library's name is the SHA-256 of a caller's
version tag, the compiler command and the source, so a source is compiled
once per machine and user, and concurrent builds (a campaign's workers)
are safe (the library is moved into place atomically).

The cache is ``$RLV_IGC_CACHE`` if set, else
``$XDG_CACHE_HOME/rlv_igc/codegen``, else ``~/.cache/rlv_igc/codegen``.

Examples
--------
>>> from rlv_igc.compiler import cache_dir, compiler_available
>>> cache_dir().is_dir()
True
>>> isinstance(compiler_available(), bool)
True
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["cache_dir", "compiler_available", "find_compiler", "compile_library"]


def cache_dir():
    """Per-user cache of compiled libraries (created if needed).

    ``$RLV_IGC_CACHE`` if set, else ``$XDG_CACHE_HOME/rlv_igc/codegen``,
    else ``~/.cache/rlv_igc/codegen``.

    Returns
    -------
    pathlib.Path
    """
    env = os.environ.get("RLV_IGC_CACHE")
    if env:
        d = Path(env)
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        d = base / "rlv_igc" / "codegen"
    d.mkdir(parents=True, exist_ok=True)
    return d


def find_compiler(cc=None):
    """The C compiler to use: ``cc`` if given and on the PATH, else ``$CC``, ``cc``, ``gcc``.

    Returns
    -------
    str or None
        None when none of them is on the PATH.
    """
    for cand in ([cc] if cc else []) + [os.environ.get("CC"), "cc", "gcc"]:
        if cand and shutil.which(cand):
            return cand
    return None


def compiler_available(cc=None):
    """True if a C compiler (``$CC``, else ``cc``/``gcc``) is on the PATH."""
    return find_compiler(cc) is not None


def compile_library(source, *, prefix, tag, flags, cc=None, verbose=False, what="C source"):
    """Compile C source into a shared library in :func:`cache_dir`, once.

    Parameters
    ----------
    source : str
        The C source.
    prefix : str
        Start of the library's file name (``{prefix}_{key}.so``).
    tag : str
        The caller's generator version, hashed with the source and the command
        (a new generator compiles anew even for the same source).
    flags : sequence of str
        Compiler flags (``-shared -fPIC`` among them).
    cc : str, optional
        Compiler (default: :func:`find_compiler`).
    verbose : bool, optional
        A line on stderr while compiling (default False).
    what : str, optional
        What is compiled, for that line.

    Returns
    -------
    path : pathlib.Path
        The ``.so``; reused when a library of the same key exists.
    seconds : float
        Time spent compiling (0 when cached).

    Raises
    ------
    RuntimeError
        No compiler, or the compiler failed (its stderr is in the message).
    """
    cc = find_compiler(cc)
    if cc is None:
        raise RuntimeError("no C compiler found (set $CC or install gcc)")
    key = hashlib.sha256((f"{tag} " + " ".join([cc, *flags]) + "\n" + source).encode()).hexdigest()[:24]
    d = cache_dir()
    so = d / f"{prefix}_{key}.so"
    if so.exists():
        return so, 0.0
    if verbose:
        print(f"rlv_igc: compiling {what} ({len(source) // 1024} kB of C) into {so} ...",
              file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(dir=d) as tmp:
        c_file = Path(tmp) / f"{prefix}_{key}.c"
        c_file.write_text(source)
        tmp_so = Path(tmp) / so.name
        proc = subprocess.run([cc, *flags, str(c_file), "-o", str(tmp_so), "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"C compiler {cc} failed ({proc.returncode}):\n{proc.stderr[-4000:]}")
        shutil.copy(c_file, d / c_file.name)        # kept beside the library for inspection
        os.replace(tmp_so, so)                        # atomic: concurrent builds are safe
    seconds = time.perf_counter() - t0
    if verbose:
        print(f"rlv_igc: compiled in {seconds:.2f} s", file=sys.stderr, flush=True)
    return so, seconds
