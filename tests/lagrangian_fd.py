"""Central differences of the relaxation's Lagrangian at a random state, shared by the solver tests.

    from lagrangian_fd import central_differences
    fd = central_differences(model, relaxation, state=2e-3, direction=1.0, eps=1e-6, seed=1)
    assert fd.matrix_error <= 1e-6

At a random displacement x (``state`` × standard normal, plus ``base``; boundary conditions applied, τ = 0.3, liquid pressure
``pressure``) and a random direction d it compares, along ±eps d: the Newton matrix (sparse part plus the mesh
functional's dense part U C Uᵀ) with the difference of the gradients; the incremental energy Φ_τ's difference
with (gradient + p g)·d; the liquid volume's difference with g·d. x is left at the state, so a test can go on.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from dolfinx.fem import petsc as fem_petsc


def central_differences(model, relaxation, state: float, direction: float, eps: float, seed: int,
                        pressure: float = 30.0, base=None) -> SimpleNamespace:
    """``base(points)``, if given: a displacement (n × 2, µm) at the nodes' reference points (n × 2)
    that the random state is added to."""
    relaxation.pressure = pressure
    rng = np.random.default_rng(seed)
    x = model.u.x.petsc_vec
    values = state * rng.standard_normal(x.getLocalSize())
    if base is not None:
        n = x.getLocalSize() // 2
        values += base(model.V.tabulate_dof_coordinates()[:n, :2]).reshape(-1)
    x.setArray(values)
    fem_petsc.set_bc(x, model.bcs)
    model.u.x.scatter_forward()
    model.tau.value = 0.3
    b0 = relaxation.assemble_gradient().copy()
    g0 = relaxation.g_volume.copy()
    A = relaxation.assemble_hessian()
    d = x.duplicate()
    d.setArray(direction * rng.standard_normal(d.getLocalSize()))
    fem_petsc.set_bc(d, model.bcs)
    Ad = A.createVecLeft()
    A.mult(d, Ad)  # sparse part + the mesh functional's dense part U C Uᵀ
    weights = relaxation.dense @ np.array([u_i.dot(d) for u_i in relaxation.U])
    for weight, u_i in zip(weights, relaxation.U):
        Ad.axpy(weight, u_i)
    gradients, phi, volume = [], [], []
    for sign in (1, -1):
        x.axpy(sign * eps, d)
        model.u.x.scatter_forward()
        gradients.append(relaxation.assemble_gradient().copy())
        phi.append(model.incremental_value())
        volume.append(model.liquid_volume())
        x.axpy(-sign * eps, d)
        model.u.x.scatter_forward()
    fd = gradients[0] - gradients[1]
    fd.scale(1 / (2 * eps))
    return SimpleNamespace(
        x=x, d=d, matrix_error=(fd - Ad).norm() / Ad.norm(),
        energy_difference=(phi[0] - phi[1]) / (2 * eps), energy_derivative=b0.dot(d) + pressure * g0.dot(d),
        volume_difference=(volume[0] - volume[1]) / (2 * eps), volume_derivative=g0.dot(d))
