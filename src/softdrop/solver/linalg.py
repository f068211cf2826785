"""Direct linear solvers: the PETSc options of each (one place) and a KSP built from them."""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (must precede petsc4py)
from petsc4py import PETSc

#: Linear solver options (one place). Every matrix factorised here is symmetric: the Newton
#: matrix is the Hessian of a Lagrangian (second derivatives of scalar forms, plus the
#: dissipation metric), the liquid's harmonic extension a Laplacian. MUMPS therefore factorises
#: it as LDLᵀ (PETSc's ``cholesky`` on a matrix not flagged SPD is MUMPS' SYM = 2, symmetric
#: indefinite with 2×2 pivots): the Newton matrix is indefinite (the pressure term −p ∂²V, the
#: shear-free liquid), and LDLᵀ takes about half the work of LU for the same stationary states
#: (measured in docs/numerics.md, "The Newton matrix as LDLᵀ"; tested in tests/test_solver.py).
#: SuperLU_DIST has no symmetric factorisation and stays LU. MUMPS' ICNTL(14) raises the
#: workspace estimate: the strongly graded meshes otherwise trigger INFOG(1) = -9 (workspace too
#: small) at the first factorisation.
LINEAR_SOLVERS: dict[str, dict[str, object]] = {
    "mumps": {
        "ksp_type": "preonly",
        "pc_type": "cholesky",
        "pc_factor_mat_solver_type": "mumps",
        "mat_mumps_icntl_14": 200,
    },
    "superlu_dist": {
        "ksp_type": "preonly",
        "pc_type": "lu",
        "pc_factor_mat_solver_type": "superlu_dist",
    },
}


def direct_solver(comm, A, name: str = "mumps") -> PETSc.KSP:
    """A KSP on ``A`` with the options of ``LINEAR_SOLVERS[name]``, set under a prefix of its own
    and removed from the global options database again; it raises if a solve fails."""
    ksp = PETSc.KSP().create(comm)
    prefix = f"softdrop_{id(ksp)}_"
    ksp.setOptionsPrefix(prefix)
    opts = PETSc.Options()
    options = LINEAR_SOLVERS[name]
    for key, value in options.items():
        opts[f"{prefix}{key}"] = value
    ksp.setFromOptions()
    for key in options:
        del opts[f"{prefix}{key}"]
    ksp.setOperators(A)
    ksp.setErrorIfNotConverged(True)
    return ksp
