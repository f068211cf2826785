"""Compiled forms and expressions with one JIT policy for the whole solver.

DOLFINx compiles each UFL form once per machine into its cache (``~/.cache/fenics``). When two
relaxations of a workflow start at the same time with a new form, one compiles and the other waits
for the compiled module, by default for at most 10 s (``dolfinx.jit.DOLFINX_DEFAULT_JIT_OPTIONS``).
The Jacobian of a case with local softening takes longer than that to compile on a loaded 2-core
machine: the waiting job died with ``TimeoutError: JIT compilation timed out`` and its case was
recorded as failed (config/hypotheses.yaml at ``default``, 1 of 152 relaxations). The wait is
therefore raised to :data:`JIT_TIMEOUT`; a compile that really failed still ends in that error.
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from dolfinx import fem

#: seconds a process waits for another process's compilation of the same form
JIT_TIMEOUT = 900
JIT_OPTIONS = {"timeout": JIT_TIMEOUT}


def form(ufl_form, **kwargs):
    """:func:`dolfinx.fem.form` with :data:`JIT_OPTIONS`."""
    return fem.form(ufl_form, jit_options=JIT_OPTIONS, **kwargs)


def expression(expr, points, **kwargs):
    """:class:`dolfinx.fem.Expression` with :data:`JIT_OPTIONS`."""
    return fem.Expression(expr, points, jit_options=JIT_OPTIONS, **kwargs)
