"""Compiled forms and expressions with one JIT policy for the whole solver.

DOLFINx compiles each UFL form once per machine into its cache (``~/.cache/fenics``). FFCx claims a
form by creating ``<module>.c`` exclusively, writes and compiles it, and marks it done with
``<module>.c.cached``; any other process that finds the ``.c`` waits for that marker, by default
for at most 10 s, then raises ``TimeoutError: JIT compilation timed out``. FFCx removes the ``.c``
when a compile fails with an exception, but not when its process is killed: a workflow job killed
while compiling (``snakemake`` interrupted, a SLURM time limit) leaves an empty ``.c`` behind,
and from then on *every* relaxation that needs that form dies after 10 s. Relaxations of the regime
and hypotheses studies failed this way on empty ``.c`` files left by runs killed hours earlier
(``docs/numerics.md``, "Stale JIT claims").

So before the first compile of a process, :func:`remove_stale_claims` deletes every ``.c`` of the
cache that has no ``.c.cached`` marker and has not changed for :data:`STALE_AFTER` seconds (far
longer than any compile of this solver), and the wait for a concurrent compile is raised to
:data:`JIT_TIMEOUT`.
"""

from __future__ import annotations

import time
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from dolfinx import fem
from dolfinx.jit import get_options

#: seconds a process waits for another process's compilation of the same form
JIT_TIMEOUT = 300
JIT_OPTIONS = {"timeout": JIT_TIMEOUT}
#: a claimed but unfinished ``.c`` untouched for this long (s) belongs to a dead process
STALE_AFTER = 600.0

_swept: set[Path] = set()


def remove_stale_claims(cache_dir: Path | str | None = None, stale_after: float = STALE_AFTER,
                        now: float | None = None) -> list[Path]:
    """Delete the ``.c`` files of the FFCx cache that no process will finish; return them.

    A ``.c`` is stale when its ``.c.cached`` marker is missing and it was last modified more than
    ``stale_after`` seconds ago. Files that vanish meanwhile (another process sweeping) are skipped.
    """
    cache = Path(cache_dir if cache_dir is not None else get_options(JIT_OPTIONS)["cache_dir"])
    now = time.time() if now is None else now
    removed = []
    for c_file in cache.glob("libffcx_*.c") if cache.is_dir() else ():
        try:
            if c_file.with_suffix(".c.cached").exists() or now - c_file.stat().st_mtime <= stale_after:
                continue
            c_file.unlink()
        except FileNotFoundError:
            continue
        removed.append(c_file)
    return removed


def _sweep_once() -> None:
    cache = Path(get_options(JIT_OPTIONS)["cache_dir"])
    if cache not in _swept:
        remove_stale_claims(cache)
        _swept.add(cache)


def form(ufl_form, **kwargs):
    """:func:`dolfinx.fem.form` with :data:`JIT_OPTIONS`, after a sweep of stale claims."""
    _sweep_once()
    return fem.form(ufl_form, jit_options=JIT_OPTIONS, **kwargs)


def expression(expr, points, **kwargs):
    """:class:`dolfinx.fem.Expression` with :data:`JIT_OPTIONS`, after a sweep of stale claims."""
    _sweep_once()
    return fem.Expression(expr, points, jit_options=JIT_OPTIONS, **kwargs)
