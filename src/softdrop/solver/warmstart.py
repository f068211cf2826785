"""Warm start: a converged neighbour's displacement carried onto a new reference mesh.

A search iterate at r_x differs from its converged neighbour at r_x' by a small change of the
pinned radius. The neighbour's displacement, evaluated on the new reference mesh (u(X) = u'(X),
:meth:`dolfinx.fem.Function.interpolate_nonmatching`; points of the new liquid outside the old
one get the polynomial of the nearest old cell), is a start whose ridge sits |r_x − r_x'| away
from the new contact point; the relaxation moves it.

A reference map that takes the new contact point onto the old one (a radial stretch) was tried
first: it stretches the nearly incompressible substrate by |r_x/r_x' − 1| and starts ~10³ fJ
above the stationary energy (coarse SG186 V = 0.85 µm³, r_x 0.98 → 0.99 µm: 20895 against
19733 fJ), and the stationary state it reached was not the cold start's. The plain transfer
reaches the cold start's state to every printed digit. Newton iterations (warm vs cold) and the
choice of :data:`MAX_DISTANCE`: docs/numerics.md, "Warm starts"; tests/test_optimum.py checks that a
warm start reaches the cold start's energy.

Across jobs (continuation in G, ``softdrop relax --save-state`` / ``--warm-start``): a relaxation's
final displacement is gathered into a serial :class:`NodalState` (P2 nodes, values, cells) and stored
in the netCDF group :data:`STATE_GROUP` of its file; another relaxation of the same reference
geometry evaluates it at its own nodes (:func:`set_displacement`: exact for every P2 field of the old
mesh, any number of ranks on either side) and relaxes from there (:func:`relax_from_state`).
Measurements: docs/numerics.md, "Continuation in G"; tests/test_continuation.py.

Across r_x (the optimum's fallback, :func:`relax_with_fallback`): the neighbour's own mesh, its
contact point moved to the new r_x by a smooth radial field that is rigid around the contact point
(:func:`transported_mesh`), carries the neighbour's deformed configuration exactly
(:func:`set_transported`). A state taken at the same reference points of another mesh folds the
cells of its old ridge and of a squeezed film (docs/numerics.md, "A fallback for the optimum").
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
import numpy as np
from dolfinx import fem

#: pseudo-time step (capillary times) a warm-started relaxation begins with (Settings.tau_initial
#: is 1e-2): measured on the case above, 1.0 took 14/21 iterations, 0.01 22/14, 10 20/20
WARM_TAU_INITIAL = 1.0
#: warm start only from a neighbour within this fraction of r_cap. Measured at `default` on the paper
#: study (docs/numerics.md "Warm starts"): neighbours within ≲ 1e-3 r_cap save 20–40 Newton iterations,
#: at 3–4e-3 r_cap none (31 vs 27 cold, SG184 G = 595 kPa), and one warm start of the G/16 droplet at
#: 2.8e-3 r_cap failed (no descent direction; the driver then relaxes cold)
MAX_DISTANCE = 1e-3
#: bounding-box padding (fraction of r_x) for the points of the new mesh outside the old one
PADDING = 0.05


def map_displacement(u_new: fem.Function, u_old: fem.Function, rx: float) -> None:
    """Set ``u_new`` (new mesh) to ``u_old`` (the neighbour's mesh) at the same reference points."""
    mesh = u_new.function_space.mesh
    cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    data = fem.create_interpolation_data(u_new.function_space, u_old.function_space, cells, padding=PADDING * rx)
    u_new.interpolate_nonmatching(u_old, cells, data)
    u_new.x.scatter_forward()


# -- a relaxation's state on disk: warm starts across jobs (continuation in G) ---------------------
#: netCDF group of a relaxation file that holds its state (``softdrop relax --save-state``); the
#: root group, which xarray and the study's collect step read, is unchanged
STATE_GROUP = "state"


@dataclass(frozen=True)
class NodalState:
    """A P2 displacement on its reference mesh, in serial form: the node coordinates X (n × 2, µm),
    the displacement at the nodes (n × 2, µm), the cells' six nodes in basix order (m × 6: the
    three vertices, then the edge opposite each vertex) and the pressure (kPa)."""

    nodes: np.ndarray
    displacement: np.ndarray
    cells: np.ndarray
    pressure: float

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """The displacement at ``points`` (k × 2, reference coordinates, µm): the P2 polynomial of
        the cell that holds each point. A point outside every cell (new boundary nodes on the
        curved liquid boundary lie outside the old polygon by O(h²)) takes the polynomial of the cell, among those
        around its nearest node, that it lies least outside of."""
        from matplotlib.tri import Triangulation
        from scipy.spatial import cKDTree

        vertices = self.cells[:, :3]
        triangulation = Triangulation(self.nodes[:, 0], self.nodes[:, 1], vertices)
        cell = np.asarray(triangulation.get_trifinder()(points[:, 0], points[:, 1]), dtype=np.int64)
        outside = np.flatnonzero(cell < 0)
        if outside.size:
            _, nearest = cKDTree(self.nodes).query(points[outside])
            for k, node in zip(outside, nearest):
                around = np.flatnonzero((self.cells == node).any(axis=1))
                worst = [self._barycentric(c, points[k : k + 1]).min() for c in around]
                cell[k] = around[int(np.argmax(worst))]
        l0, l1, l2 = self._barycentric(cell, points).T
        basis = np.stack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                          4 * l1 * l2, 4 * l0 * l2, 4 * l0 * l1], axis=1)  # basix P2 triangle
        return np.einsum("kj,kjc->kc", basis, self.displacement[self.cells[cell]])

    def _barycentric(self, cell, points: np.ndarray) -> np.ndarray:
        """Barycentric coordinates (k × 3) of ``points`` in the straight triangles ``cell``."""
        x = self.nodes[self.cells[np.atleast_1d(cell), :3]]  # k × 3 × 2
        e1, e2, d = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], points - x[:, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        l1 = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        l2 = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        return np.stack([1 - l1 - l2, l1, l2], axis=1)


def gather_state(model, pressure: float) -> NodalState | None:
    """The model's displacement as a :class:`NodalState` on rank 0 (None on the other ranks).
    Collective."""
    V = model.V
    imap, bs = V.dofmap.index_map, V.dofmap.index_map_bs
    owned = imap.size_local
    cells = np.arange(model.mesh.topology.index_map(model.mesh.topology.dim).size_local, dtype=np.int32)
    local_to_global = imap.local_to_global(np.arange(owned + imap.num_ghosts, dtype=np.int32))
    parts = (
        local_to_global[:owned],
        V.tabulate_dof_coordinates()[:owned, :2],
        model.u.x.array[: owned * bs].reshape(-1, bs),
        local_to_global[V.dofmap.list[cells]],
    )
    gathered = model.mesh.comm.gather(parts, root=0)
    if model.mesh.comm.rank != 0:
        return None
    n = imap.size_global
    nodes, displacement = np.empty((n, 2)), np.empty((n, bs))
    for index, x, u, _ in gathered:
        nodes[index], displacement[index] = x, u
    return NodalState(nodes, displacement, np.concatenate([c for *_, c in gathered]).astype(np.int64), pressure)


def saved_state(spec, model, result):
    """The relaxation's final state as the Dataset of its file's STATE_GROUP (rank 0; None on the
    other ranks), with what a warm start checks: convergence, status, G and the reference geometry.
    Collective."""
    state = gather_state(model, result.pressure)
    if state is None:
        return None
    geometry = spec.attributes()
    return state_dataset(state, converged=int(result.converged), status=result.status, G=spec.G,
                         **{key: float(geometry[key]) for key in SAME_GEOMETRY})


def state_dataset(state: NodalState, **attrs):
    """The state as an xarray Dataset (the STATE_GROUP of a relaxation file)."""
    import xarray as xr

    node, cell = ("node",), ("cell", "cell_node")
    return xr.Dataset(
        {
            "node_r": (node, state.nodes[:, 0], {"units": "um", "long_name": "reference radius of the P2 node"}),
            "node_z": (node, state.nodes[:, 1], {"units": "um", "long_name": "reference height of the P2 node"}),
            "u_r": (node, state.displacement[:, 0], {"units": "um", "long_name": "radial displacement"}),
            "u_z": (node, state.displacement[:, 1], {"units": "um", "long_name": "vertical displacement"}),
            "cells": (cell, state.cells.astype(np.int32), {"long_name": "P2 nodes of each triangle (basix order)"}),
            "pressure": ((), state.pressure, {"units": "kPa", "long_name": "liquid pressure (volume multiplier)"}),
        },
        attrs=attrs,
    )


def read_state(path) -> tuple[NodalState, dict]:
    """The state (and its attributes: ``converged``, ``G``, …) stored in a relaxation file."""
    import xarray as xr

    with xr.open_dataset(path, group=STATE_GROUP) as ds:
        state = NodalState(
            np.column_stack([ds.node_r.values, ds.node_z.values]),
            np.column_stack([ds.u_r.values, ds.u_z.values]),
            ds.cells.values.astype(np.int64),
            float(ds.pressure),
        )
        return state, dict(ds.attrs)


def set_displacement(model, state: NodalState) -> None:
    """Start ``model`` from ``state`` at the same reference points (a different mesh of the same
    reference geometry: a neighbour in G meshes for its own ℓ); the Dirichlet values are kept
    exactly and the pressure estimate is the state's."""
    points = model.V.tabulate_dof_coordinates()[:, :2]  # every local node, ghosts included
    model.u.x.array[:] = state.evaluate(points).reshape(-1)
    for bc in model.bcs:
        bc.set(model.u.x.array)  # the homogeneous Dirichlet values, exactly
    model.u.x.scatter_forward()
    model.pressure_guess = state.pressure


#: reference-geometry attributes a state must share with the case it starts (relative tolerance)
SAME_GEOMETRY = ("volume", "rx", "H", "L")


def relax_from_state(spec, path, msh=None, quiet: bool = False):
    """``run_case(spec)`` started from the state in relaxation file ``path`` (continuation: a
    neighbour in G of the same reference geometry, softdrop.study.config). The far-field start
    is used instead when that relaxation did not converge, and replaces a warm start that does
    not converge (its Newton iterations are reported as ``n_newton_wasted``). Raises ValueError
    when the file has no state or another reference geometry. Returns run_case's triple."""
    from softdrop.solver.case import run_case

    log = _log(quiet)
    state, attrs = _checked_state(spec, path, "--warm-start", SAME_GEOMETRY)
    if state is None:  # a failed neighbour (also one recorded by softdrop record-failure) has no state
        log(f"warm start: {path} did not converge ({attrs['status']}); relaxing from the far-field state")
        return run_case(spec, msh=msh, quiet=quiet)
    log(f"warm start from {path} (G = {attrs['G']} kPa, pressure {state.pressure:.4g} kPa)")
    return relax_warm(spec, lambda m: set_displacement(m, state), msh=msh, quiet=quiet, log=log)


#: what a fallback state must share with the case (:func:`relax_with_fallback`): r_x may differ
FALLBACK_GEOMETRY = ("volume", "H", "L")


def relax_with_fallback(spec, path, relax, msh=None, quiet: bool = False):
    """``relax()`` (run_case's triple), and if that does not converge, a second relaxation from
    the state in relaxation file ``path``: a converged relaxation of the same V, H and L at
    another r_x. Used for the optimum at r_x*, whose far-field start is fragile on soft
    substrates, with the case's grid relaxation nearest to r_x* (docs/numerics.md, "A fallback for
    the optimum").

    The second relaxation runs on the neighbour's own mesh with its contact point moved to r_x*
    (:func:`transported_mesh`) and starts from the neighbour's deformed configuration exactly
    (:func:`set_transported`): nothing of the state is interpolated, so a start with cells folded
    by the transfer cannot occur. Where that mesh cannot be used (it is not reproduced node for
    node, or the move would change a cell's area by more than :data:`TRANSPORT_MAX_AREA_CHANGE`)
    the state is taken at the same reference points of the case's own mesh instead, its ridge then
    |Δr_x| from the new contact point. The first attempt's Newton iterations are the result's
    ``n_newton_wasted``, and ``warm_start`` is 1. A fallback that does not converge either is
    returned as it ended. Raises ValueError when ``path`` holds another V, H or L (before any
    relaxation); a file that is no relaxation or holds no state only loses the fallback (a
    warning), since the first attempt does not need it."""
    log = _log(quiet)
    try:
        state, attrs = _checked_state(spec, path, "--fallback-start", FALLBACK_GEOMETRY)
    except MissingState as err:  # e.g. a grid relaxation written before its study stored states
        log(f"warning: no fallback: {err}")
        state, attrs = None, {}
    ds, model, result = relax()
    if result.converged or state is None:
        return ds, model, result
    wasted = result.n_newton + int(ds["n_newton_wasted"])
    log(f"fallback: {result.status} after {result.n_newton} Newton iterations; relaxing from {path} "
        f"(r_x = {attrs['rx']} µm, pressure {state.pressure:.4g} kPa)")
    moved = transported_mesh(spec, path, state, log)
    if moved is None:
        ds, model, result = _run_warm(spec, lambda m: set_displacement(m, state), msh=msh, quiet=quiet)
    else:
        mesh_data, points, description = moved
        ds, model, result = _run_warm(spec, lambda m: set_transported(m, state, points), mesh_data=mesh_data,
                                      quiet=quiet)
        ds.attrs["mesh_file"] = description
    ds["n_newton_wasted"] = ds["n_newton_wasted"].copy(data=np.int32(wasted))
    return ds, model, result


#: support of the contact point's move (:func:`transported_mesh`): ρ₂ = TRANSPORT_SUPPORT ·
#: min(r_x, H, L − r_x) of the neighbour, so that the axis, the wafer and the wall stay in place
TRANSPORT_SUPPORT = 0.8
#: a move that changes the area of a reference cell by more than this factor is not used
TRANSPORT_MAX_AREA_CHANGE = 4.0


def transported_mesh(spec, path, state: NodalState, log):
    """The mesh of the neighbour relaxation in file ``path`` with its contact point moved to
    ``spec``'s r_x, and the P2 nodes before the move: (mesh data, reference points, description),
    or None (logged) where it cannot serve. Collective.

    The neighbour's mesh is its mesh file if that still exists, else meshed again from its stored
    geometry and sizes; it must hold the state's P2 nodes exactly. Its nodes move radially by
    δ ψ(ρ) e_r, δ = r_x − r_x', with ψ the profile of the contact line's configurational force
    (softdrop.solver.shape_derivative: 1 within ρ₂/4 of the old contact point, C¹ to 0 at ρ₂ =
    :data:`TRANSPORT_SUPPORT`·min(r_x', H, L − r_x')): the contact point and the refined cells
    around it move rigidly, the axis, the wafer and the wall do not, and Γ_as, Γ_ls stay at z = H.
    The liquid is then scaled vertically to the exact volume (softdrop.solver.mesh.
    correct_liquid_volume): the liquid's reference shape carries no energy. The result is a mesh
    of ``spec``'s reference domain up to that shape."""
    from pathlib import Path

    import xarray as xr
    from mpi4py import MPI
    from scipy.spatial import cKDTree

    from softdrop.solver.mesh import Geometry, Resolution, correct_liquid_volume, create_mesh
    from softdrop.solver.shape_derivative import SUPPORT_INNER, velocity_profile

    if spec.softening.active:  # a softening profile is attached to the contact point: it would move with it
        log("fallback: a softened substrate keeps its mesh; the state is taken at the same reference points")
        return None
    with xr.open_dataset(path) as neighbour:
        attrs = dict(neighbour.attrs)
        rx_old = float(neighbour["rx"])
    g = spec.geometry
    source = Geometry.create(g.volume, rx_old, g.H, g.L, g.shape)
    mesh_file = attrs.get("mesh_file", "none")
    comm = MPI.COMM_WORLD
    if mesh_file != "none" and Path(mesh_file).is_file():
        data = create_mesh(comm, source, msh=mesh_file, refinement=spec.softening)
    else:
        mesh_file = "meshed again"
        sizes = {key: float(attrs[f"mesh_{key}"]) for key in ("h_min", "growth", "h_interface", "h_far", "h_ridge")}
        data = create_mesh(comm, source, Resolution(name=attrs.get("resolution", "custom"), **sizes),
                           refinement=spec.softening)
    mesh = data.mesh
    # the P2 nodes before the move, in the order of the model's displacement space (the same element
    # on the same mesh has the same dofmap; set_transported checks it)
    points = fem.functionspace(mesh, ("Lagrange", 2, (2,))).tabulate_dof_coordinates()[:, :2]
    distance = cKDTree(state.nodes).query(points)[0] if len(points) else np.zeros(0)
    if comm.allreduce(float(distance.max(initial=0.0)), op=MPI.MAX) > 1e-9 * g.rx:
        log(f"fallback: the mesh of {path} ({mesh_file}) does not hold its state's nodes; "
            "the state is taken at the same reference points of this case's mesh")
        return None
    x = mesh.geometry.x
    cells = mesh.geometry.dofmaps[0]
    before = _signed_areas(x, cells)
    rho2 = TRANSPORT_SUPPORT * min(source.rx, source.H, source.L - source.rx)
    delta = g.rx - source.rx
    x[:, 0] += delta * velocity_profile(np.hypot(x[:, 0] - source.rx, x[:, 1] - source.H), SUPPORT_INNER * rho2, rho2)
    change = _signed_areas(x, cells) / before
    smallest = comm.allreduce(float(change.min(initial=1.0)), op=MPI.MIN)
    worst = max(comm.allreduce(float(change.max(initial=1.0)), op=MPI.MAX), 1 / smallest if smallest > 0 else np.inf)
    if worst > TRANSPORT_MAX_AREA_CHANGE:
        what = "invert a cell" if smallest <= 0 else f"change a cell's area by a factor {worst:.3g}"
        log(f"fallback: moving the contact point of {path} by {delta:+.4g} µm would {what} (at most a factor "
            f"{TRANSPORT_MAX_AREA_CHANGE:g}); the state is taken at the same reference points of this case's mesh")
        return None
    correct_liquid_volume(mesh, data.cell_tags, g)
    log(f"fallback: on the mesh of {path} with its contact point moved by {delta:+.4g} µm "
        f"(support {rho2:.4g} µm, cell areas changed by at most {worst:.3g})")
    return data, points, f"{mesh_file} of r_x = {rx_old:g}, contact point moved to r_x = {g.rx:g}"


def _signed_areas(x, cells) -> np.ndarray:
    p = x[cells][:, :3, :2]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))


def set_transported(model, state: NodalState, points: np.ndarray) -> None:
    """Start ``model`` (on the moved mesh of :func:`transported_mesh`) from ``state``'s deformed
    configuration: every P2 node X' of the moved mesh, at ``points`` X before the move, goes to
    χ'(X) = X + u'(X), i.e. u(X') = u'(X) + X − X'. The deformed mesh is the neighbour's, so the
    volume, every interface and the orientation of every cell are the neighbour's."""
    moved = model.V.tabulate_dof_coordinates()[:, :2]
    substrate = points[:, 1] <= model.geometry.H  # the move is radial there: the heights stay
    if moved.shape != points.shape or not np.array_equal(moved[substrate, 1], points[substrate, 1]):
        raise RuntimeError("set_transported: the model's P2 nodes are not those of transported_mesh")
    model.u.x.array[:] = (state.evaluate(points) + points - moved).reshape(-1)
    for bc in model.bcs:
        bc.set(model.u.x.array)  # the homogeneous Dirichlet values, exactly (the move keeps them)
    model.u.x.scatter_forward()
    model.pressure_guess = state.pressure


class MissingState(ValueError):
    """A relaxation file that cannot start another relaxation: no relaxation, or no stored state."""


def _checked_state(spec, path, option: str, same: tuple[str, ...]):
    """(state, attributes) of relaxation file ``path``, checked against ``spec`` on the keys
    ``same``; (None, {"status": …}) when that relaxation did not converge. Raises ValueError
    naming ``option`` when the file has another geometry, :class:`MissingState` when it is no
    relaxation or holds no state."""
    import math

    import xarray as xr

    try:
        with xr.open_dataset(path) as relaxation:
            converged, status = int(relaxation["converged"]), relaxation.attrs.get("status", "unknown")
    except (OSError, KeyError, ValueError) as err:
        raise MissingState(f"{option}: {path} is no relaxation file: {err}") from None
    if not converged:
        return None, {"status": status}
    try:
        state, attrs = read_state(path)
    except (OSError, KeyError, ValueError) as err:
        raise MissingState(f"{option}: {path} holds no relaxation state (written by softdrop relax "
                           f"--save-state): {err}") from None
    geometry = spec.attributes()
    for key in same:
        if not math.isclose(float(attrs[key]), float(geometry[key]), rel_tol=1e-9):
            raise ValueError(f"{option}: {path} is a relaxation with {key} = {attrs[key]}, this case has "
                             f"{key} = {geometry[key]}: its state needs the same {', '.join(same)}")
    return state, attrs


def relax_warm(spec, start, *, msh=None, quiet: bool = False, log=None):
    """``run_case(spec)`` from the state ``start(model)`` sets (τ₀ = :data:`WARM_TAU_INITIAL`, no
    stiff start). A warm start that does not converge is replaced by the far-field start; its
    Newton iterations are the result's ``n_newton_wasted``, and ``log(message)`` is told. The one
    warm-start driver of the search (softdrop.solver.optimum) and the continuation."""
    from softdrop.solver.case import run_case

    ds, model, result = _run_warm(spec, start, msh=msh, quiet=quiet)
    if result.converged:
        return ds, model, result
    wasted = result.n_newton
    if log is not None:
        log(f"warm start: {result.status} after {wasted} Newton iterations; relaxing from the far-field state")
    ds, model, result = run_case(spec, msh=msh, quiet=quiet)
    ds["n_newton_wasted"] = ds["n_newton_wasted"].copy(data=np.int32(wasted))
    return ds, model, result


def _run_warm(spec, start, *, msh=None, quiet: bool = False, mesh_data=None):
    """``run_case(spec)`` from the state ``start(model)`` sets, with τ₀ = :data:`WARM_TAU_INITIAL`
    (run_case then skips the stiff start)."""
    import dataclasses

    from softdrop.solver.case import run_case

    warm = dataclasses.replace(spec, settings={**spec.settings, "tau_initial": WARM_TAU_INITIAL})
    return run_case(warm, msh=msh, quiet=quiet, initial_guess=start, mesh_data=mesh_data)


def _log(quiet):
    import sys

    from mpi4py import MPI

    def log(message):
        if not quiet and MPI.COMM_WORLD.rank == 0:
            print(message, file=sys.stderr, flush=True)

    return log
