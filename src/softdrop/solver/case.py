"""One case, end to end: parameters → mesh → relaxation → observables → Dataset.

This is the function behind ``softdrop relax``; tests and benchmarks call it directly.
All validation happens in :func:`CaseSpec.create` before anything expensive starts: every case
parameter through its declaration in :mod:`softdrop.core.registry` (so a bad value is named as
on the command line), then the tension construction, the geometry and the mesh sizes.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

from softdrop.core import materials, registry
from softdrop.core.hypotheses import Softening, SurfaceElasticity
from softdrop.core.registry import ENERGY_VARIANTS
from softdrop.solver.mesh import Geometry, Resolution


@dataclass(frozen=True)
class CaseSpec:
    """Everything that defines one relaxation (µm, kPa, mN/m, degree)."""

    substrate: str
    geometry: Geometry
    G: float
    K: float | None
    tensions: materials.Tensions
    theta_s: float
    energy: str
    resolution: Resolution
    settings: dict = field(default_factory=dict)
    softening: Softening = field(default_factory=Softening)
    surface: SurfaceElasticity | None = None  # None: W_ij = γ_ij J_s (the paper's)

    @classmethod
    def create(
        cls,
        substrate: str = "SG186",
        volume: float = 0.85,
        rx: float = 1.0,
        *,
        G: float | None = None,
        K: float | None = None,
        H: float | None = None,
        L: float | None = None,
        theta_s: float = 0.0,
        gamma_as: float | None = None,
        gamma_al: float | None = None,
        gamma_ls: float | None = None,
        softening: str | None = None,
        softening_s: float | None = None,
        softening_w: float | None = None,
        skin_depth: float | None = None,
        upsilon_as: float | None = None,
        upsilon_ls: float | None = None,
        Lambda_as: float | None = None,
        Lambda_ls: float | None = None,
        energy: str = "paper",
        resolution: str = "default",
        initial_shape: str = "cap",
        lambda_c: float | None = None,
        h_min: float | None = None,
        growth: float | None = None,
        h_interface: float | None = None,
        h_far: float | None = None,
        **settings,
    ) -> "CaseSpec":
        """Validate the inputs; raises ValueError naming the offending parameter.

        The case parameters are the keywords named in :data:`softdrop.core.registry.PARAMETERS`
        (``None``: the default the registry describes).
        """
        given = registry.validate(dict(
            substrate=substrate, volume=volume, H=H, G=G, theta_s=theta_s, K=K, L=L,
            gamma_as=gamma_as, gamma_al=gamma_al, gamma_ls=gamma_ls, rx=rx,
            softening=softening, softening_s=softening_s, softening_w=softening_w, skin_depth=skin_depth,
            upsilon_as=upsilon_as, upsilon_ls=upsilon_ls, Lambda_as=Lambda_as, Lambda_ls=Lambda_ls,
        ))
        soft = Softening(given["softening"] or "none", 1.0 if given["softening_s"] is None else given["softening_s"],
                         given["softening_w"], given["skin_depth"])
        sub = materials.get_substrate(given["substrate"])
        G = sub.G if G is None else given["G"]
        if energy not in ENERGY_VARIANTS:
            raise ValueError(f"energy must be one of {ENERGY_VARIANTS}, got {energy!r}")
        tensions = materials.case_tensions(sub, *(given[k] for k in ("theta_s", *registry.TENSIONS)))
        materials.check_regime(given["rx"], tensions.gamma_al / G)
        H = sub.H if H is None else given["H"]
        geometry = Geometry.create(given["volume"], given["rx"], H, given["L"], initial_shape)
        # The refinement length: the case's own elastocapillary length γ_al/G, unless given
        # (a study that shares one mesh between cases passes one λ_c to all of them).
        lam = tensions.gamma_al / G if lambda_c is None else lambda_c
        res = Resolution.preset(
            resolution, rx=geometry.rx, H=geometry.H, lambda_c=lam, h_min=h_min, growth=growth, h_interface=h_interface, h_far=h_far
        )
        surface = SurfaceElasticity.create(tensions, *(given[k] for k in ("upsilon_as", "upsilon_ls", "Lambda_as", "Lambda_ls")))
        return cls(sub.name, geometry, G, given["K"], tensions, float(given["theta_s"] or 0.0), energy, res, settings,
                   softening=soft, surface=surface)

    def _surface(self) -> SurfaceElasticity:
        return self.surface or SurfaceElasticity.create(self.tensions)

    def attributes(self) -> dict:
        t = self.tensions
        return {
            "substrate": self.substrate,
            "volume": self.geometry.volume,
            "rx": self.geometry.rx,
            "rz": self.geometry.rz,
            "H": self.geometry.H,
            "L": self.geometry.L,
            "initial_shape": self.geometry.shape,
            "G": self.G,
            "theta_s": self.theta_s,
            "gamma_as": t.gamma_as,
            "gamma_al": t.gamma_al,
            "gamma_ls": t.gamma_ls,
            "young_angle": t.young_angle,
            "softening": self.softening.profile,
            "softening_s": self.softening.s,
            "softening_w": math.nan if self.softening.w is None else self.softening.w,
            "skin_depth": math.nan if self.softening.delta is None else self.softening.delta,
            **self._surface().attributes(),
            "energy_variant": self.energy,
            "resolution": self.resolution.name,
            **{f"mesh_{k}": v for k, v in asdict(self.resolution).items() if k != "name"},
        }


def run_case(spec: CaseSpec, comm=None, msh=None, quiet: bool = False, initial_guess=None, mesh_data=None):
    """Relax one case; returns (Dataset, model, RelaxationResult). ``initial_guess(model)``, if
    given, sets the start instead of the far-field state (a warm start, softdrop.solver.warmstart).
    ``mesh_data``, if given, is the mesh of the case's reference domain instead of the one meshed
    from ``spec`` or read from ``msh`` (the optimum's fallback on its neighbour's moved mesh,
    softdrop.solver.warmstart.transported_mesh). The outputs are written by
    :func:`softdrop.solver.fields.write_outputs`."""
    import dolfinx_solver  # noqa: F401  (must precede dolfinx / petsc4py)
    import dolfinx
    from mpi4py import MPI

    from softdrop import __version__
    from softdrop.solver.mesh import create_mesh
    from softdrop.solver.model import DropletModel, Parameters
    from softdrop.solver.observables import observables
    from softdrop.core.output import relaxation_dataset
    from softdrop.solver.fields import SubstrateFields
    from softdrop.solver.relax import Relaxation, Settings

    comm = MPI.COMM_WORLD if comm is None else comm
    t0 = time.perf_counter()
    if mesh_data is None:
        mesh_data = create_mesh(comm, spec.geometry, spec.resolution, msh=msh, refinement=spec.softening)
    params = Parameters.create(spec.G, spec.tensions, K=spec.K, energy=spec.energy, softening=spec.softening,
                               surface=spec.surface)
    res = spec.resolution
    model = DropletModel(mesh_data, spec.geometry, params)
    model.set_initial_guess()
    if initial_guess is not None:
        initial_guess(model)
    settings = {"stiff_start": initial_guess is None, **spec.settings}  # Settings.stiff_start
    relaxation = Relaxation(model, Settings(quiet=quiet, **settings))
    result = relaxation.run()
    values, curves = observables(model)
    substrate = SubstrateFields(model)
    values["stretch_radius"] = substrate.radius_above()
    # what the r_x fit minimises: the energy without its numerical terms (softdrop.solver.model)
    values["energy_physical"] = values["energy"] - values["energy_mesh"] - values["energy_barrier"]
    # W_ij > 0 over the stretches reached (softdrop.core.hypotheses): else the state is no
    # physical solution of the model, reported as failed.
    surface_failure = values.pop("surface_energy_status")
    if surface_failure is not None:
        result.converged, result.status = False, f"failed: {surface_failure}"
    values.update(
        pressure=result.pressure,
        liquid_min_jacobian=result.liquid_min_jacobian,
        min_orientation=result.min_orientation,
        converged=float(result.converged),
        n_steps=result.n_steps,
        n_rejected=result.n_rejected,
        n_newton=result.n_newton,
        warm_start=int(initial_guess is not None),
        n_newton_wasted=0,
        wall_time=result.wall_time,
        n_dofs=model.V.dofmap.index_map.size_global * model.V.dofmap.index_map_bs,
    )
    attrs = {
        "title": "stationary droplet on a soft substrate (softdrop relax)",
        **spec.attributes(),
        "K": params.K,
        "orientation_barrier": int(relaxation.settings.orientation_barrier),  # 0: softdrop relax --no-orientation-barrier
        "status": result.status,
        "arc_fit_status": values.pop("arc_fit_status"),  # "ok" or why contact_angle is NaN
        "mesh_file": str(msh) if msh is not None else "none",
        "mpi_ranks": comm.size,
        "setup_time": time.perf_counter() - t0 - result.wall_time,
        "softdrop_version": __version__,
        "dolfinx_version": dolfinx.__version__,
    }
    ds = relaxation_dataset(values, curves, result.history, attrs, stretch=substrate.samples())
    return ds, model, result

