"""softdrop.solver.jit: a form claimed in the FFCx cache by a killed process no longer kills every
later relaxation that needs it (it used to: TimeoutError after 10 s, the case recorded as failed)."""

from __future__ import annotations

import os
import time

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from softdrop.solver import jit


def _touch(path, age_s: float, text: str = ""):
    path.write_text(text)
    t = time.time() - age_s
    os.utime(path, (t, t))
    return path


def test_only_unfinished_old_claims_are_removed(tmp_path):
    stale = _touch(tmp_path / "libffcx_forms_aaa.c", 3600)           # empty, an hour old, never finished
    done = _touch(tmp_path / "libffcx_forms_bbb.c", 3600, "int x;")  # finished: its marker exists
    _touch(tmp_path / "libffcx_forms_bbb.c.cached", 3600)
    busy = _touch(tmp_path / "libffcx_forms_ccc.c", 5)               # being compiled right now
    other = _touch(tmp_path / "notes.c", 3600)                       # not FFCx's
    assert jit.remove_stale_claims(tmp_path) == [stale]
    assert not stale.exists() and done.exists() and busy.exists() and other.exists()
    assert jit.remove_stale_claims(tmp_path / "missing") == []


def test_a_form_whose_claim_was_left_by_a_killed_process_still_compiles(tmp_path, monkeypatch):
    """Compile a form into a private cache, then leave its cache as a killed compile would (an empty
    .c, no marker, no module) and compile the same form again in a fresh sweep: without the sweep
    FFCx waits out the timeout and raises."""
    monkeypatch.setattr(jit, "JIT_OPTIONS", {"timeout": 3, "cache_dir": str(tmp_path)})
    monkeypatch.setattr(jit, "_swept", set())
    domain = mesh.create_unit_square(MPI.COMM_SELF, 2, 2)
    x = ufl.SpatialCoordinate(domain)
    # a form nobody else compiles (its signature includes this test's constant)
    integrand = x[0] ** 3 * 0.123456789 + x[1]
    first = fem.assemble_scalar(jit.form(integrand * ufl.dx))
    (c_file,) = tmp_path.glob("libffcx_forms_*.c")
    for p in tmp_path.glob(c_file.stem + "*"):
        if p != c_file:
            p.unlink()
    _touch(c_file, 2 * jit.STALE_AFTER)
    with pytest.raises(TimeoutError):  # what every relaxation met before softdrop.solver.jit
        fem.form(integrand * ufl.dx, jit_options={"timeout": 1, "cache_dir": str(tmp_path)})
    _touch(c_file, 2 * jit.STALE_AFTER)
    monkeypatch.setattr(jit, "_swept", set())
    again = fem.assemble_scalar(jit.form(integrand * ufl.dx))
    assert again == pytest.approx(first)
    assert c_file.with_suffix(".c.cached").exists()
