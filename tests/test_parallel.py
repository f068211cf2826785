"""MPI: ``mpiexec -n 2 softdrop relax`` reaches the serial stationary state and writes one file.

Both runs go through the real command line (``sys.executable -m softdrop.cli``), the parallel
one under the virtual environment's own ``mpiexec`` (MPICH Hydra of the mpi4py/PETSc build). A
missing ``mpiexec`` is a failure, not a skip: the solver is meant to run in parallel.

Tolerances (measured on the coarse reference case, serial vs 2 ranks, 2 cores,
``pytest tests/test_parallel.py -s`` prints every difference):

* The three cases now take the same step sequences in serial and parallel and agree to round-off: |ΔE| ≤ 7.3e-12 fJ,
  every length ≤ 2e-15 µm, contact angle ≤ 1e-13°, solid angle ≤ 1.2e-11°, volume error ≤ 1.3e-15. Parallel MUMPS
  rounds differently, so a run may still stop one step earlier or later: the stopping rule accepts a state once the
  energy changes by less than ``energy_tol``·E₀ + 1e-13·|E| ≈ 2e-9 fJ, which with an earlier solver version (34 vs
  32 accepted steps) showed as |ΔE| = 3.9e-10 fJ, lengths ≤ 1e-10 µm and angles ≤ 5.5e-8°. The bounds below allow
  that stopping noise (energies 5e-9 fJ, lengths 1e-9 µm, angles 1e-6° / 1e-5°), still 10⁵ times finer than the
  discretisation error (tests/test_convergence.py).
* The liquid's interior and its Γ_al nodes carry no zero-energy modes any more (exact volume constraint, no energy
  on the interior, an exact mesh functional on Γ_al): the Γ_al nodes of the two runs coincide to 1.4e-15 µm
  (they slid by up to 6e-5 µm along the interface with the earlier solver). Γ_al is still compared as a curve
  (normal offset ≤ 1e-9 µm, tangential ≤ 1e-8 µm); Γ_ls and Γ_as node by node.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

RANKS = 2
TIMEOUT = 600  # s; a deadlocked collective must not hang the suite

CASES = {
    # the brief's command: reference droplet, coarse preset, mesh made in memory, quiet
    "reference": ["--volume", "0.85", "--rx", "1.0", "--resolution", "coarse", "--quiet"],
    # the same with the other relaxation scheme (full minimisation of every Kelvin–Voigt step)
    "reference-minimising": ["--volume", "0.85", "--rx", "1.0", "--resolution", "coarse", "--scheme", "minimising",
                             "--quiet"],
    # Neumann construction, mesh read from a .msh file on rank 0 and distributed; progress on
    "neumann-msh": ["--volume", "0.85", "--rx", "1.0", "--resolution", "coarse", "--theta-s", "40", "--mesh", "{mesh}"],
}

SCALAR_TOLERANCES = {  # absolute
    "energy": 5e-9, "energy_elastic": 5e-9, "energy_volumetric": 5e-9, "energy_as": 5e-9,
    "energy_al": 5e-9, "energy_ls": 5e-9,
    "tpcl_r": 1e-9, "tpcl_z": 1e-9, "far_field_z": 1e-9, "tpcl_elevation": 1e-9, "indentation": 1e-9,
    "contact_angle": 1e-6, "solid_angle": 1e-5, "arc_radius": 1e-9, "volume_error": 1e-12, "pressure": 1e-6,
    "converged": 0, "n_dofs": 0,
}


def find_mpiexec() -> str:
    venv_mpiexec = Path(sys.executable).parent / "mpiexec"
    if venv_mpiexec.is_file() and os.access(venv_mpiexec, os.X_OK):
        return str(venv_mpiexec)
    found = shutil.which("mpiexec")
    if found is None:
        pytest.fail(f"mpiexec not found (neither {venv_mpiexec} nor on PATH): the parallel solver cannot be tested")
    return found


def clean_env() -> dict[str, str]:
    """The environment without the variables of an enclosing MPI launcher (a nested mpiexec
    would otherwise try to join it)."""
    prefixes = ("PMI_", "PMIX_", "OMPI_", "HYDRA_", "MPIR_", "I_MPI_")
    return {k: v for k, v in os.environ.items() if not k.startswith(prefixes)}


def relax(args: list[str], out: Path, ranks: int | None) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "softdrop.cli", "relax", *args, "--out", str(out)]
    if ranks is not None:
        cmd = [find_mpiexec(), "-n", str(ranks), *cmd]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, env=clean_env(), cwd=out.parent)
    assert r.returncode == 0, f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="module", params=sorted(CASES))
def runs(request, tmp_path_factory):
    """(serial dataset, parallel dataset, parallel CompletedProcess, directory)."""
    tmp = tmp_path_factory.mktemp(request.param)
    mesh = tmp / "mesh.msh"
    args = [a.format(mesh=mesh) for a in CASES[request.param]]
    if "--mesh" in args:
        r = subprocess.run([sys.executable, "-m", "softdrop.cli", "mesh", "--volume", "0.85", "--rx", "1.0",
                            "--resolution", "coarse", "--out", str(mesh)], capture_output=True, text=True,
                           timeout=TIMEOUT, env=clean_env())
        assert r.returncode == 0, r.stderr
    (tmp / "serial").mkdir()
    (tmp / "mpi").mkdir()
    relax(args, tmp / "serial" / "case.nc", None)
    par = relax(args, tmp / "mpi" / "case.nc", RANKS)
    with xr.open_dataset(tmp / "serial" / "case.nc") as s, xr.open_dataset(tmp / "mpi" / "case.nc") as p:
        yield s.load(), p.load(), par, args, tmp / "mpi"


def test_parallel_run_writes_one_output_once(runs):
    serial, par, proc, args, directory = runs
    assert par.attrs["mpi_ranks"] == RANKS and serial.attrs["mpi_ranks"] == 1
    assert par.attrs["status"] == "converged" and int(par.converged) == 1
    assert proc.stdout.count("wrote ") == 1, proc.stdout  # rank 0 only
    assert proc.stdout.count("converged: energy") == 1, proc.stdout
    assert sorted(p.name for p in directory.iterdir()) == ["case.nc"]  # no temporary, no per-rank copies
    if "--quiet" in args:
        assert "step" not in proc.stderr, proc.stderr
    else:  # progress printed by rank 0 only: one table header, one summary
        assert proc.stderr.count("energy/fJ") == 1, proc.stderr
        assert proc.stderr.count("converged:") == 1, proc.stderr


def test_parallel_scalars_match_serial(runs):
    serial, par, *_ = runs
    diffs = {name: abs(float(par[name]) - float(serial[name])) for name in SCALAR_TOLERANCES}
    print("\n" + "\n".join(f"  {n:18s} serial {float(serial[n]):.12g}  mpi {float(par[n]):.12g}  |Δ| {d:.2e}"
                           for n, d in diffs.items()))
    bad = {n: d for n, d in diffs.items() if d > SCALAR_TOLERANCES[n]}
    assert not bad, f"serial and {RANKS}-rank stationary states differ: {bad}"
    # a threshold crossing on the nodes: agreement to 2 %, or unresolved (NaN) in both
    assert float(par.stretch_radius) == pytest.approx(float(serial.stretch_radius), rel=0.02, nan_ok=True)


def curve(ds, key):
    return (ds[f"{key}_R0"].values, ds[f"{key}_Z0"].values, ds[f"{key}_r"].values, ds[f"{key}_z"].values)


@pytest.mark.parametrize("key", ["al", "ls", "as"])
def test_parallel_curves_are_complete_and_match(runs, key):
    """Every interface node exactly once, in the serial order, at the serial position."""
    serial, par, *_ = runs
    R, Z, r, z = curve(serial, key)
    Rp, Zp, rp, zp = curve(par, key)
    assert len(Rp) == len(R), f"Γ_{key}: {len(Rp)} nodes gathered from {RANKS} ranks, {len(R)} in serial"
    ref = np.round(np.column_stack([Rp, Zp]), 10)
    assert len(np.unique(ref, axis=0)) == len(ref), f"Γ_{key}: duplicated nodes after the gather"
    np.testing.assert_allclose(Rp, R, atol=1e-12)
    np.testing.assert_allclose(Zp, Z, atol=1e-12)
    if key != "al":
        assert np.max(np.hypot(rp - r, zp - z)) <= 1e-9
        return
    tangent = np.column_stack([np.gradient(r), np.gradient(z)])
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    d = np.column_stack([rp - r, zp - z])
    along = np.abs(np.sum(d * tangent, axis=1))
    normal = np.abs(d[:, 0] * tangent[:, 1] - d[:, 1] * tangent[:, 0])
    print(f"\n  Γ_al: max normal offset {normal.max():.2e} µm, max tangential slide {along.max():.2e} µm")
    assert normal.max() <= 1e-9, "Γ_al of the parallel run is not the serial curve"
    assert along.max() <= 1e-8, "Γ_al nodes slid along the interface"


def test_state_saved_by_two_ranks_restarts_a_serial_relaxation_where_it_stopped(tmp_path):
    """``--save-state`` gathers the P2 displacement of every rank into one serial field: a serial
    relaxation of the same case started from it (``--warm-start``) begins at the parallel run's
    stationary energy and volume, and stays there."""
    args = ["--volume", "0.85", "--rx", "1.0", "--resolution", "coarse", "--quiet"]
    relax([*args, "--save-state"], tmp_path / "mpi.nc", RANKS)
    relax([*args, "--warm-start", str(tmp_path / "mpi.nc")], tmp_path / "restart.nc", None)
    with xr.open_dataset(tmp_path / "mpi.nc") as par, xr.open_dataset(tmp_path / "restart.nc") as restart, \
            xr.open_dataset(tmp_path / "mpi.nc", group="state") as state:
        assert state.sizes["node"] * 2 == int(par.n_dofs)  # every node once
        assert int(restart.warm_start) == 1 and int(restart.converged) == 1
        start, end = restart.history_energy.values[0], float(restart.energy)
        assert start == pytest.approx(float(par.energy), abs=1e-8)  # the gathered state is the parallel one
        assert end == pytest.approx(float(par.energy), abs=5e-9) and end <= start + 1e-9
        assert abs(float(restart.volume_error)) < 1e-12


FALLBACK_SCRIPT = '''
import json, sys
import dolfinx_solver  # noqa: F401
from mpi4py import MPI
from softdrop.solver.case import CaseSpec, run_case
from softdrop.solver.fields import write_outputs
from softdrop.solver.warmstart import relax_with_fallback, saved_state
case = dict(substrate="SG186", volume=0.85738, rx=0.5, H=5.0, G=0.188, resolution="coarse", max_steps=400)
spec = CaseSpec.create(**case)
ds, model, result = run_case(spec, quiet=True)
write_outputs(ds, sys.argv[1], model, state=saved_state(spec, model, result))
MPI.COMM_WORLD.barrier()
target = CaseSpec.create(**{**case, "rx": 0.53})
capped = CaseSpec.create(**{**case, "rx": 0.53, "max_steps": 3})
ds, _, result = relax_with_fallback(target, sys.argv[1], lambda: run_case(capped, quiet=True), quiet=True)
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"converged": result.converged, "energy": float(ds.energy), "mesh_file": ds.attrs["mesh_file"],
                      "volume_error": float(ds.volume_error), "min_orientation": float(ds.min_orientation)}))
'''


def test_the_optimums_fallback_on_the_moved_mesh_runs_on_two_ranks(tmp_path):
    """The optimum's fallback (warmstart.transported_mesh, set_transported) on a distributed mesh: every
    rank moves its nodes and carries its part of the neighbour's deformed configuration, and the
    relaxation reaches the serial run's state (measured: 22 Newton iterations on both)."""
    import json

    script = tmp_path / "fallback.py"
    script.write_text(FALLBACK_SCRIPT)
    results = []
    for ranks, name in ((None, "serial"), (RANKS, "mpi")):
        cmd = [sys.executable, str(script), str(tmp_path / f"{name}.nc")]
        if ranks is not None:
            cmd = [find_mpiexec(), "-n", str(ranks), *cmd]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, env=clean_env(), cwd=tmp_path)
        assert r.returncode == 0, f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
        results.append(json.loads(r.stdout.strip().splitlines()[-1]))
    serial, parallel = results
    assert serial["converged"] and parallel["converged"]
    assert "contact point moved to r_x = 0.53" in parallel["mesh_file"]
    assert parallel["energy"] == pytest.approx(serial["energy"], abs=1e-8)
    assert abs(parallel["volume_error"]) < 1e-12 and parallel["min_orientation"] > 0
