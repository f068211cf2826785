"""The substrate's stretch field and the ParaView fields of a stationary state.

The paper's local stretch sqrt(tr(FᵀF)/3) with the axisymmetric 3×3 deformation gradient

    F = I + [[∂_r u_r, 0, ∂_z u_r], [0, u_r/r, 0], [∂_r u_z, 0, ∂_z u_z]]

of the *substrate only*: the liquid has no reference configuration of physical meaning (its
interior nodes carry no energy and follow the interfaces through the dissipation), so its F
measures mesh motion, not material stretch. On the axis the hoop term u_r/r is 0/0; its limit
∂u_r/∂r (u_r vanishes on the axis) is taken there, so the field is finite everywhere.

:class:`SubstrateFields` works on the substrate as a submesh: the displacement interpolated
onto it (the same P2 space, so exactly), the stretch evaluated at the P2 nodes of every cell
and averaged over the cells sharing a node (the gradient jumps between cells; the average is
what a node-based colour map shows). From it come

* :meth:`SubstrateFields.samples`: the stretch at every P2 node in deformed coordinates, stored
  by ``softdrop relax`` as ``stretch_r``, ``stretch_z``, ``stretch`` (dimension ``stretch_point``)
  and drawn by the ``stretch`` figure;
* :meth:`SubstrateFields.radius_above`: the largest deformed distance from the contact line of a
  node where the stretch exceeds 1.1, NaN when the mesh does not resolve it (that region lies
  within the cells that touch the contact point);
* :func:`write_fields`: ParaView (VTX/ADIOS2) folders ``displacement.bp`` (P2, whole domain),
  ``subdomains.bp`` (cell tags, DG0: 1 substrate, 2 liquid) and ``stretch.bp`` (stretch and
  displacement, P2, on the substrate only).
"""

from __future__ import annotations

import math
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import ufl
from dolfinx import fem, la
from dolfinx.mesh import create_submesh

from softdrop.core.output import STRETCH_THRESHOLD
from softdrop.solver import jit
from softdrop.solver.mesh import LIQUID, SUBSTRATE
from softdrop.solver.model import stretch_measure

#: Points with r below this fraction of the domain width L lie on the axis (the mesh's axis nodes
#: have r = 0 exactly; the smallest mesh size is ≥ 5e-10 of the domain, softdrop.solver.mesh).
AXIS_TOLERANCE = 1e-12
#: Cell tag values written to ``subdomains.bp`` (the mesh's physical groups).
SUBDOMAINS = {"substrate": SUBSTRATE, "liquid": LIQUID}


def axisymmetric_stretch(u, x, r_axis: float):
    """sqrt(tr(FᵀF)/3) of the axisymmetric displacement ``u`` at the points ``x``, with the
    hoop stretch u_r/r replaced by its limit ∂u_r/∂r where r ≤ ``r_axis``."""
    hoop = ufl.conditional(ufl.gt(x[0], r_axis), u[0] / x[0], u[0].dx(0))
    D = ufl.as_matrix([[u[0].dx(0), 0, u[0].dx(1)], [0, hoop, 0], [u[1].dx(0), 0, u[1].dx(1)]])
    return stretch_measure(ufl.Identity(3) + D)


class SubstrateFields:
    """Displacement and stretch of a :class:`~softdrop.solver.model.DropletModel`'s current
    state on the substrate submesh (module docstring)."""

    def __init__(self, model):
        mesh = model.mesh
        tdim = mesh.topology.dim
        self.model = model
        cells = model.cell_tags.find(SUBSTRATE).astype(np.int32)
        self.mesh, entity_map, _, _ = create_submesh(mesh, tdim, cells)
        cell_map = self.mesh.topology.index_map(tdim)
        self.cells = np.arange(cell_map.size_local + cell_map.num_ghosts, dtype=np.int32)
        self.owned_cells = self.cells[: cell_map.size_local]
        parent = np.asarray(entity_map.sub_topology_to_topology(self.cells, False), dtype=np.int32)
        self.V = fem.functionspace(self.mesh, ("Lagrange", 2, (2,)))
        self.u = fem.Function(self.V, name="displacement")
        self.u.interpolate(model.u, cells0=parent, cells1=self.cells)
        self.u.x.scatter_forward()
        self.Q = fem.functionspace(self.mesh, ("Lagrange", 2))
        x = ufl.SpatialCoordinate(self.mesh)
        points = self.Q.element.interpolation_points
        r_axis = AXIS_TOLERANCE * model.geometry.L
        self.stretch = fem.Function(self.Q, name="stretch")
        self.stretch.x.array[:] = self._nodal(jit.expression(axisymmetric_stretch(self.u, x, r_axis), points), 1)[:, 0]
        self.position = self._nodal(jit.expression(x + self.u, points), 2)  # deformed (r, z) per node

    def _nodal(self, expression, size: int) -> np.ndarray:
        """The average over the cells sharing each P2 node of ``expression`` (evaluated at every
        cell's P2 nodes), on the local nodes (owned and ghost) of ``Q``: shape (nodes, size)."""
        index_map = self.Q.dofmap.index_map
        n = index_map.size_local + index_map.num_ghosts
        values = expression.eval(self.mesh, self.owned_cells).reshape(self.owned_cells.size, -1, size)
        dofs = self.Q.dofmap.list[self.owned_cells]
        out = np.empty((n, size))
        for column in range(size + 1):  # the sums of every component, then the counts
            vec = la.vector(index_map, 1)
            vec.array[:] = 0.0
            np.add.at(vec.array, dofs.ravel(), values[..., column].ravel() if column < size else 1.0)
            vec.scatter_reverse(la.InsertMode.add)
            vec.scatter_forward()
            if column < size:
                out[:, column] = vec.array
            else:
                out /= vec.array[:, None]
        return out

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r, z, stretch) at every P2 node of the substrate, deformed coordinates (µm), gathered
        on every rank."""
        n_owned = self.Q.dofmap.index_map.size_local
        local = np.column_stack([self.position[:n_owned], self.stretch.x.array[:n_owned]])
        data = np.vstack(self.mesh.comm.allgather(local))
        return data[:, 0], data[:, 1], data[:, 2]

    def radius_above(self, threshold: float = STRETCH_THRESHOLD) -> float:
        """Largest deformed distance (µm) from the contact line of a node where the stretch
        exceeds ``threshold``; NaN when no node beyond the cells that touch the contact point does
        (the region is then not resolved by the mesh: its size is below theirs)."""
        r, z, s = self.samples()
        tip = self._deformed_contact_point()
        distance = np.hypot(r - tip[0], z - tip[1])
        hot = s > threshold
        radius = float(distance[hot].max()) if hot.any() else 0.0
        return radius if radius > self.first_ring() else math.nan

    def first_ring(self) -> float:
        """Largest deformed distance (µm) from the contact point of the nodes of the substrate
        cells that touch it: the scale below which the mesh resolves nothing."""
        X = self.Q.tabulate_dof_coordinates()[:, :2]
        contact = np.asarray(self.model.geometry.contact_point)
        tip = self._deformed_contact_point()
        dofs = self.Q.dofmap.list[self.owned_cells]
        at_tip = np.hypot(*(X - contact).T) <= AXIS_TOLERANCE * self.model.geometry.L
        ring = dofs[at_tip[dofs].any(axis=1)].ravel()
        local = float(np.hypot(*(self.position[ring] - tip).T).max()) if ring.size else 0.0
        from mpi4py import MPI

        return self.mesh.comm.allreduce(local, op=MPI.MAX)

    def _deformed_contact_point(self) -> np.ndarray:
        X = self.Q.tabulate_dof_coordinates()[:, :2]
        contact = np.asarray(self.model.geometry.contact_point)
        n_owned = self.Q.dofmap.index_map.size_local
        d = np.hypot(*(X[:n_owned] - contact).T)
        local = [self.position[int(np.argmin(d))]] if n_owned and d.min() <= AXIS_TOLERANCE * self.model.geometry.L else []
        found = [p for part in self.mesh.comm.allgather(local) for p in part]
        return np.asarray(found[0])


def write_fields(model, directory, substrate: SubstrateFields | None = None) -> None:
    """ParaView (VTX, ADIOS2 BP4) folders in ``directory``: ``displacement.bp`` (P2, the whole
    domain), ``subdomains.bp`` (DG0 ``subdomain``: 1 substrate, 2 liquid) and ``stretch.bp``
    (``stretch`` and ``displacement``, P2, on the substrate only; no liquid values, no NaN)."""
    from dolfinx.io import VTXWriter

    substrate = substrate or SubstrateFields(model)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    comm = model.mesh.comm
    tags = fem.Function(fem.functionspace(model.mesh, ("DG", 0)), name="subdomain")
    tags.x.array[:] = np.nan
    dofs = tags.function_space.dofmap.list
    for value in SUBDOMAINS.values():
        tags.x.array[dofs[model.cell_tags.find(value), 0]] = value
    tags.x.scatter_forward()
    if np.isnan(tags.x.array).any():
        raise RuntimeError("a cell of the mesh is neither substrate nor liquid")
    for name, functions in (("displacement.bp", [model.u]), ("subdomains.bp", [tags]),
                            ("stretch.bp", [substrate.stretch, substrate.u])):
        with VTXWriter(comm, directory / name, functions, engine="BP4") as writer:
            writer.write(0.0)


def write_outputs(ds, out, model, fields_dir=None, substrate: SubstrateFields | None = None, state=None) -> None:
    """Write the relaxation's netCDF file ``out`` and (``fields_dir``) its ParaView folders so
    that either both exist, complete, or neither does (:func:`softdrop.core.atomic.atomic_outputs`;
    the .nc appears last). ``state`` (rank 0: the Dataset of
    :func:`softdrop.solver.warmstart.state_dataset`) goes into the .nc's group
    :data:`~softdrop.solver.warmstart.STATE_GROUP`, for warm starts of other jobs. Collective:
    every rank calls it; the fields are written by all ranks, the .nc and the renames by rank 0."""
    import os

    from mpi4py import MPI

    from softdrop.core.atomic import atomic_outputs
    from softdrop.core.output import to_netcdf

    comm = model.mesh.comm
    paths = ([fields_dir] if fields_dir is not None else []) + [out]
    token = comm.bcast(os.getpid() if comm.rank == 0 else None, root=0)
    with atomic_outputs(paths, token=token, commit=comm.rank == 0) as tmps:
        if fields_dir is not None:
            write_fields(model, tmps[0], substrate)
        error = None
        if comm.rank == 0:
            try:
                to_netcdf(ds, tmps[-1])
                if state is not None:
                    from softdrop.solver.warmstart import STATE_GROUP

                    state.to_netcdf(tmps[-1], mode="a", group=STATE_GROUP, engine="netcdf4")
            except Exception as err:  # noqa: BLE001  (re-raised below, after the other ranks know)
                error = err
        if not comm.allreduce(error is None, op=MPI.LAND):
            raise error if error is not None else RuntimeError("rank 0 could not write the netCDF file")
