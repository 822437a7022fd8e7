"""Compiled CasADi functions, cached on disk.

CasADi generates C for a set of functions; the system's C compiler turns it
into a shared library once, and every later process loads that library
instead of compiling again.  A library is named by a hash of everything that
goes into it (the generated code, the compiler and its flags, CasADi's
version), so a change to the model gives a new file and a stale one is never
loaded.  Without a C compiler (or with ``CATAPULT_OPT_COMPILE=0``) `compiled`
returns None and the caller evaluates the functions in CasADi's virtual
machine instead: slower, same numbers.

The cache directory is ``$CATAPULT_OPT_CACHE`` if set, else
``$XDG_CACHE_HOME/catapult_opt``, else ``~/.cache/catapult_opt``.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import signal
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

from . import interrupts

#: flags of the compiler
FLAGS = ("-O2", "-shared", "-fPIC")


def cache_dir() -> Path:
    """Where compiled libraries are kept (created on first use)."""
    given = os.environ.get("CATAPULT_OPT_CACHE")
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "catapult_opt"


def compiler() -> str | None:
    """The C compiler to use: ``$CC``, else cc, gcc or clang on the PATH; None if none.

    ``CATAPULT_OPT_COMPILE=0`` switches compilation off.
    """
    if os.environ.get("CATAPULT_OPT_COMPILE", "1").strip().lower() in ("0", "no", "false"):
        return None
    given = os.environ.get("CC")
    candidates = [given] if given else ["cc", "gcc", "clang"]
    for name in candidates:
        path = shutil.which(name)
        if path:
            return path
    return None


def keyed_path(name: str, *parts: str, suffix: str = "") -> Path:
    """A file in the cache named by ``name`` and a hash of ``parts`` (and CasADi's version).

    Anything that depends on what went into it (generated code, a serialised
    NLP) gets a new name when any part changes, so a stale file is never read.
    """
    key = hashlib.sha256("\n".join([*parts, ca.__version__]).encode()).hexdigest()
    return cache_dir() / f"{name}-{key[:20]}{suffix}"


def source(functions: list[ca.Function], name: str) -> str:
    """The C code CasADi generates for ``functions``, as one translation unit."""
    with tempfile.TemporaryDirectory() as tmp:
        generator = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        for f in functions:
            generator.add(f)
        generator.generate(tmp + os.sep)
        return (Path(tmp) / f"{name}.c").read_text(encoding="utf-8")


def compiled(functions: list[ca.Function], name: str) -> dict[str, ca.Function] | None:
    """``functions`` compiled to C and loaded, by name; None without a compiler.

    Parameters
    ----------
    functions : list of casadi.Function
        Functions to generate together (each keeps its name).
    name : str
        Stem of the library's file name.

    A compilation that fails (a broken compiler) warns once and returns None,
    so that the caller falls back to the virtual machine.
    """
    cc = compiler()
    if cc is None:
        return None
    code = source(functions, name)
    library = keyed_path(name, code, cc, *FLAGS, suffix=".so")
    if not library.is_file():
        try:
            compile_library(code, cc, library)
        except (OSError, subprocess.CalledProcessError) as err:
            detail = getattr(err, "stderr", None) or str(err)
            warnings.warn(f"compiling {name} with {cc} failed ({str(detail).strip()[:200]}); "
                          "evaluating in CasADi's virtual machine instead", stacklevel=2)
            return None
    try:
        return {f.name(): ca.external(f.name(), str(library)) for f in functions}
    except RuntimeError as err:  # a library that does not load (another machine's)
        warnings.warn(f"loading {library} failed ({str(err).strip()[:200]}); evaluating in "
                      "CasADi's virtual machine instead", stacklevel=2)
        return None


def compile_library(code: str | tuple[str, ...], cc: str, library: Path,
                    flags: tuple = FLAGS) -> None:
    """Compile ``code`` (one translation unit or several) into ``library``.

    Through temporary files and a rename: two processes compiling the same
    library at once each write their own; the rename makes either result
    appear whole.
    """
    units = (code,) if isinstance(code, str) else code
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        c_files = [Path(tmp) / f"code{k}.c" for k in range(len(units))]
        for c_file, text in zip(c_files, units):
            c_file.write_text(text, encoding="utf-8")
        out = Path(tmp) / library.name
        _run([cc, *flags, *map(str, c_files), "-o", str(out), "-lm"])
        os.replace(out, library)


def _run(command: list[str]) -> None:
    """Run the compiler; on an interrupt, end it and the processes it started.

    The compiler driver runs its passes (cc1, as, ld) as child processes, in
    a session of their own here, so that Ctrl-C or a kill of this process
    stops them all rather than leaving them compiling into a deleted folder.
    """
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        while True:  # in steps, for a signal recorded by `interrupts.deferred` to stop it
            try:
                _, stderr = proc.communicate(timeout=0.2)
                break
            except subprocess.TimeoutExpired:
                interrupts.check()
    except BaseException:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        raise
    if proc.returncode:
        raise subprocess.CalledProcessError(proc.returncode, command, stderr=stderr)
