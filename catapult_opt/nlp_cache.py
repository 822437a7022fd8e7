"""Launch NLPs compiled once and kept on disk (``catapult-opt compile``).

Building an NLP costs its symbolic construction and IPOPT's derivative
functions (about 0.12 s for the paper's problems); a compiled one loads in a
few milliseconds and solves faster.  `compile_nlp` builds the NLP of a
`transcription.Structure`, generates C for the functions IPOPT calls
(objective, constraints, their gradient, Jacobian and the Lagrangian's
Hessian), the figures and the Lagrangian's gradient in the parameters, and
compiles them into one shared library beside a small description of the
NLP's layout.  `load` finds them by the structure and by the source of the
modules the NLP is built from (a change to the model gives a new key), so a
stale library is never loaded; `optimiser.nlp_for` tries it before building.

Serialising the NLP with CasADi instead was measured and not kept: loading
the serialised IPOPT solver (12 MB) took 0.11 s, longer than building it.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import tempfile
import time
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from .cache import compile_library, compiler, keyed_path, source
from .files import write_atomic
from .transcription import LaunchNLP, Structure

#: the modules an NLP is built from: a change to any of them is a new cache key
SOURCES = ("atmosphere.py", "dynamics.py", "energy.py", "phases.py", "settings.py",
           "transcription.py", "vocabulary.py")
#: optimisation level of the compiler
LEVEL = "-O1"
#: seconds a scenario takes to compile at LEVEL, by fidelity (measured on 2 cores)
SECONDS = {"paper": 22, "full": 52}
#: the functions IPOPT calls (nlp_grad: the multipliers of the parameters at the end)
NLP_FUNCTIONS = ("nlp_f", "nlp_g", "nlp_grad", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def _key(structure: Structure) -> list[str]:
    package = resources.files("catapult_opt")
    sources = [hashlib.sha256(package.joinpath(name).read_bytes()).hexdigest()
               for name in SOURCES]
    return [repr(structure), LEVEL, *sources]


def paths(structure: Structure) -> tuple[Path, Path]:
    """The library and the layout file of a structure's compiled NLP."""
    key = _key(structure)
    return keyed_path("nlp", *key, suffix=".so"), keyed_path("nlp", *key, suffix=".json")


def _digest(library: Path) -> str:
    return hashlib.sha256(library.read_bytes()).hexdigest()


def load(structure: Structure) -> LaunchNLP | None:
    """The compiled NLP of a structure, if `compile_nlp` made one for this code; else None.

    The library must be the very file `compile_nlp` wrote (its SHA-256 is in
    the layout file: loading a damaged shared library would crash the
    process), and the layout must fit the library's functions; else None,
    and the NLP is built.
    """
    library, layout_file = paths(structure)
    if not (library.is_file() and layout_file.is_file()):
        return None
    try:
        layout = json.loads(layout_file.read_text(encoding="utf-8"))
        if layout.pop("sha256") != _digest(library):
            return None
        return LaunchNLP.compiled(structure, str(library), layout)
    except (RuntimeError, ValueError, KeyError, TypeError, AttributeError, OSError):
        return None  # another machine's, or damaged


def compile_nlp(structure: Structure, on_start: Callable[[], None] | None = None
                ) -> tuple[Path, float]:
    """Compile a structure's NLP into the cache; return the library and the seconds taken.

    ``on_start()`` is called once the compiler and the cache directory are
    found usable, before the work (to say that it may take a while).

    Raises
    ------
    RuntimeError
        When there is no C compiler (``$CC``, cc, gcc or clang), the cache
        directory cannot be written or the compiler fails.
    """
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set CC, or install gcc): the NLP stays "
                           "built at run time")
    library, layout = paths(structure)
    try:  # before the minutes of work, not after
        library.parent.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=library.parent).close()
    except OSError as err:
        raise RuntimeError(f"the cache directory {library.parent} cannot be written "
                           f"({err.strerror or err}); set CATAPULT_OPT_CACHE to a directory "
                           "that can") from None
    t0 = time.perf_counter()
    if on_start is not None:
        on_start()
    nlp = LaunchNLP(structure)
    solver = nlp._solver(warm=False)
    # the functions CasADi's generate_dependencies writes (which can only write to the
    # working directory): the oracle, by whose symbols CasADi finds an NLP in a
    # library, and the derivatives IPOPT calls
    functions = [solver.oracle(), *(solver.get_function(name) for name in NLP_FUNCTIONS)]
    code = source([*functions, nlp._figures, nlp.lagrangian_function()], "nlp")
    try:
        compile_library(code, cc, library, flags=(LEVEL, "-shared", "-fPIC"))
    except (OSError, subprocess.CalledProcessError) as err:
        detail = getattr(err, "stderr", None) or str(err)
        raise RuntimeError(f"compiling the NLP with {cc} failed: {detail.strip()[:300]}"
                           ) from None
    # written after the library, which it names by its digest: a reader sees all or none
    write_atomic(layout, json.dumps({**nlp.layout(), "sha256": _digest(library)}))
    return library, time.perf_counter() - t0
