"""The netCDF contract of one relaxation (``softdrop relax``) and of a failed one.

One file per relaxation: the case parameters of :data:`softdrop.core.registry.PARAMETERS` as
scalar coordinates (so a study dataset is combined from the files by their coordinates), the
scalars of :data:`SCALARS`, the interface curves on their own node dimensions, the step history
and the remaining inputs and versions as attributes. A relaxation that produced no output is
stood for by :func:`failure_dataset`: the same coordinates, ``converged = 0`` and a status.
Every file is written by :func:`write_netcdf`, atomically (:mod:`softdrop.core.atomic`).
Other engineers add scalars to :data:`SCALARS`; the study datasets and figures pick them up.
"""

from __future__ import annotations

import os
from pathlib import Path

from softdrop.core import registry
from softdrop.core.atomic import atomic_write


#: name -> (units, long_name) of the scalar variables.
SCALARS: dict[str, tuple[str, str]] = {
    "energy": ("fJ", "free energy of the stationary state (full 2π)"),
    "energy_elastic": ("fJ", "neo-Hookean elastic energy of the substrate"),
    "energy_volumetric": ("fJ", "volumetric energy K/2 (J - 1)^2 of the substrate (the liquid is incompressible)"),
    "energy_as": ("fJ", "air-substrate interface energy"),
    "energy_al": ("fJ", "air-liquid interface energy"),
    "energy_ls": ("fJ", "liquid-substrate interface energy"),
    "energy_mesh": ("fJ", "liquid mesh-quality terms (zero for a uniform map of the liquid; included in energy)"),
    "energy_barrier": ("fJ", "substrate orientation barrier (zero with --no-orientation-barrier, and unless a cell's in-plane Jacobian or hoop stretch falls below 0.1 at a vertex, edge midpoint or centroid; included in energy)"),
    "energy_physical": ("fJ", "free energy without the numerical terms: energy - energy_mesh - energy_barrier (what the r_x fit uses)"),
    "tpcl_r": ("um", "radius of the three-phase contact line"),
    "tpcl_z": ("um", "height of the three-phase contact line"),
    "far_field_z": ("um", "height of the deformed substrate surface at the outer wall"),
    "tpcl_elevation": ("um", "contact-line height above the far-field substrate surface"),
    "indentation": ("um", "depression of the liquid-substrate interface on the axis below the far-field surface"),
    "contact_angle": ("degree", "apparent contact angle: where the arc fitted to the air-liquid interface meets the far-field substrate plane"),
    "arc_radius": ("um", "radius of the fitted air-liquid arc"),
    "arc_centre_z": ("um", "height of the centre of the fitted air-liquid arc"),
    "arc_fit_rms": ("um", "RMS distance of the air-liquid nodes from the fitted arc"),
    "arc_fit_points": ("1", "air-liquid nodes used by the arc fit (too few: contact_angle and the arc are NaN, attribute arc_fit_status says why)"),
    # Microscopic angles at the contact line, from the P2 tangents of the interfaces at the
    # contact point (softdrop.solver.contact; docs/numerics.md, "Contact-line angles").
    "solid_angle": ("degree", "opening angle of the solid at the contact line, between the air-substrate and liquid-substrate tangents"),
    "liquid_angle": ("degree", "opening angle of the liquid at the contact line, between the air-liquid and liquid-substrate tangents"),
    "air_angle": ("degree", "opening angle of the air at the contact line, between the air-substrate and air-liquid tangents"),
    "tip_force_residual": ("1", "|gamma_as t_as + gamma_al t_al + gamma_ls t_ls| / gamma_al with the tangents t_ij at the contact point (0: Neumann's law)"),
    "tip_resolution": ("um", "longest deformed first edge of the three interfaces at the contact point: the scale of the angle measurement"),
    "volume_error": ("1", "relative error of the deformed droplet volume"),
    # Solid interfaces with W_ij(J_s) (softdrop.core.hypotheses, softdrop.solver.surface_stress)
    "surface_stretch_as": ("1", "surface stretch J_s = |cof(F) N| of the air-substrate interface at the contact line"),
    "surface_stretch_ls": ("1", "surface stretch J_s = |cof(F) N| of the liquid-substrate interface at the contact line"),
    "surface_stress_as": ("mN/m", "surface stress dW_as/dJ_s of the air-substrate interface at the contact line"),
    "surface_stress_ls": ("mN/m", "surface stress dW_ls/dJ_s of the liquid-substrate interface at the contact line"),
    "surface_stretch_min_as": ("1", "smallest surface stretch J_s on the air-substrate interface"),
    "surface_stretch_max_as": ("1", "largest surface stretch J_s on the air-substrate interface"),
    "surface_stretch_min_ls": ("1", "smallest surface stretch J_s on the liquid-substrate interface"),
    "surface_stretch_max_ls": ("1", "largest surface stretch J_s on the liquid-substrate interface"),
    "surface_energy_min": ("mN/m", "smallest surface energy density W_ij(J_s) of the solid interfaces over the stretches reached (must be positive)"),
    "liquid_min_jacobian": ("1", "smallest det F of the liquid's mesh at the end (the liquid interior carries no energy: a mesh folded during the flow is replaced by its harmonic extension, softdrop.solver.liquid_mesh)"),
    "min_orientation": ("1", "smallest in-plane Jacobian or hoop stretch of the substrate's cells at the end, at their quadrature points, centroids and edge midpoints (<= 0: a P2 cell folded between the points where the energy is evaluated; docs/numerics.md)"),
    "pressure": ("kPa", "liquid pressure over the air's: the Lagrange multiplier of the volume constraint"),
    "stretch_radius": ("um", "largest deformed distance from the contact line of a substrate P2 node where the stretch sqrt(tr(F^T F)/3) exceeds 1.1 (NaN: not resolved, within the cells touching the contact line)"),
    "converged": ("1", "1 if a stationary state was reached"),
    "n_steps": ("1", "accepted pseudo-time steps"),
    "n_rejected": ("1", "rejected pseudo-time steps"),
    "n_newton": ("1", "Newton iterations (linear solves) in total"),
    "warm_start": ("1", "1 if the relaxation started from a converged neighbour's state (continuation), 0 from the far-field state"),
    "n_newton_wasted": ("1", "Newton iterations of a warm start that did not converge and was replaced by the relaxation from the far-field state (not in n_newton)"),
    "wall_time": ("s", "wall time of the relaxation"),
    "n_dofs": ("1", "displacement degrees of freedom"),
}

#: Variables that count or flag: stored as 32-bit integers (in a study, where cells without a
#: relaxation are missing, with the fill value INTEGER_FILL); flags carry CF flag_values and
#: flag_meanings (and no units).
INTEGERS = ("converged", "n_steps", "n_rejected", "n_newton", "warm_start", "n_newton_wasted", "n_dofs", "arc_fit_points", "history_newton")
INTEGER_FILL = -1
FLAGS = {"converged": ((0, 1), "not_converged converged"), "warm_start": ((0, 1), "far_field neighbour")}


def integer_attrs(name: str, attrs: dict) -> dict:
    """The CF attributes of the integer variable ``name`` (``opt_`` prefix allowed) from its
    units/long_name ``attrs``: flags get flag_values/flag_meanings instead of units."""
    import numpy as np

    flag = FLAGS.get(name.removeprefix("opt_"))
    if flag is None:
        return dict(attrs)
    values, meanings = flag
    out = {k: v for k, v in attrs.items() if k != "units"}
    return {**out, "flag_values": np.array(values, np.int32), "flag_meanings": meanings}


#: name -> (units, long_name) of the per-step history variables (dimension ``step``).
HISTORY: dict[str, tuple[str, str]] = {
    "history_energy": ("fJ", "free energy after each accepted step"),
    "history_tau": ("1", "pseudo-time step in capillary times mu0 r_x / gamma_al"),
    "history_newton": ("1", "Newton iterations of each accepted step"),
}

#: The paper's stretch threshold: regions where sqrt(tr(FᵀF)/3) > 1.1 (``stretch_radius``).
STRETCH_THRESHOLD = 1.1
#: name -> (units, long_name) of the substrate's stretch field at its P2 nodes (dimension
#: ``stretch_point``; softdrop.solver.fields).
FIELD = {
    "stretch_r": ("um", "deformed radial coordinate of a substrate P2 node"),
    "stretch_z": ("um", "deformed vertical coordinate of a substrate P2 node"),
    "stretch": ("1", "local stretch sqrt(tr(F^T F)/3) of the substrate at a P2 node (average over its cells)"),
}

#: per-node variables of the solid interfaces (``as_stretch``, ``ls_stress``, …)
NODE_VARIABLES: dict[str, tuple[str, str]] = {
    "stretch": ("1", "surface stretch J_s = |cof(F) N|"),
    "stress": ("mN/m", "surface stress dW/dJ_s"),
}

CURVES = {"al": "air-liquid interface", "ls": "liquid-substrate interface", "as": "air-substrate interface"}


def relaxation_dataset(values: dict, curves: dict, history, attrs: dict, stretch=None) -> xr.Dataset:
    """The Dataset of one relaxation: scalars, interface curves, the step history and (when
    given, as arrays (r, z, stretch)) the substrate's stretch field of :data:`FIELD`.

    ``attrs`` are the case's inputs and provenance; those named in the registry become scalar
    coordinates with their CF attributes, the rest stay global attributes.
    """
    import numpy as np
    import xarray as xr

    data = {}
    for name, (units, long_name) in SCALARS.items():
        attrs_ = {"units": units, "long_name": long_name}
        if name in INTEGERS:
            data[name] = xr.Variable((), np.int32(values[name]), integer_attrs(name, attrs_))
        else:
            data[name] = xr.Variable((), np.float64(values[name]), attrs_)
    for key, description in CURVES.items():
        c = curves[key]
        dim = f"{key}_node"
        for name, (units, long_name) in NODE_VARIABLES.items():
            if getattr(c, name, None) is not None:
                data[f"{key}_{name}"] = xr.Variable((dim,), np.asarray(getattr(c, name), float),
                                                    {"units": units, "long_name": f"{long_name} of the {description} nodes"})
        for coord, arr, units in (("r", c.r, "um"), ("z", c.z, "um"), ("R", c.R, "um"), ("Z", c.Z, "um")):
            where = "deformed" if coord in "rz" else "reference"
            axis = "radial" if coord in "rR" else "vertical"
            data[f"{key}_{coord if coord in 'rz' else coord + '0'}"] = xr.Variable(
                (dim,), np.asarray(arr, float), {"units": units, "long_name": f"{where} {axis} coordinate of the {description} nodes"}
            )
    accepted = [h for h in history if h.accepted]
    for name, field in (("history_energy", "energy"), ("history_tau", "tau"), ("history_newton", "newton")):
        units, long_name = HISTORY[name]
        data[name] = xr.Variable(("step",), np.array([getattr(h, field) for h in accepted],
                                                     np.int32 if name in INTEGERS else float),
                                 {"units": units, "long_name": long_name})
    if stretch is not None:
        for name, arr in zip(FIELD, stretch):
            units, long_name = FIELD[name]
            data[name] = xr.Variable(("stretch_point",), np.asarray(arr, float), {"units": units, "long_name": long_name})
    inputs = {k: v for k, v in attrs.items() if k in registry.BY_NAME}
    ds = xr.Dataset(data, coords=parameter_coords(inputs),
                    attrs={k: _attr(v) for k, v in attrs.items() if k not in inputs})
    ds["step"] = xr.Variable(("step",), np.array([h.step for h in accepted], np.int32),
                             {"units": "1", "long_name": "pseudo-time step index"})
    ds.attrs.setdefault("Conventions", "CF-1.10")
    ds.attrs.setdefault("title", "stationary droplet on a soft substrate (softdrop relax)")
    ds.attrs.setdefault("history", history_entry("softdrop relax"))
    return ds


def history_entry(what: str) -> str:
    """A CF ``history`` line: UTC time, the softdrop version and the command that wrote the file."""
    import shlex
    import sys
    from datetime import datetime, timezone

    from softdrop import __version__

    when = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    argv = " ".join(shlex.quote(a) for a in sys.argv[1:])
    return f"{when}: {what} (softdrop {__version__}){': ' + argv if argv else ''}"


def parameter_coords(values: dict) -> dict:
    """Scalar coordinates (with units and long_name) of the case parameters in ``values``."""
    import xarray as xr

    coords = {}
    for name, value in values.items():
        p = registry.BY_NAME[name]
        attrs = {"long_name": p.long_name, **({"units": p.units} if p.units else {})}
        coords[name] = xr.Variable((), float(value) if p.numeric else str(value), attrs)
    return coords


def failure_dataset(status: str, parameters: dict) -> xr.Dataset:
    """The file that stands for a relaxation without output: its case parameters as scalar
    coordinates, ``converged = 0`` and the ``status`` (why it failed), ``failed = 1``."""
    import numpy as np
    import xarray as xr

    from softdrop import __version__

    converged = xr.Variable((), np.int32(0), integer_attrs("converged", {"long_name": SCALARS["converged"][1]}))
    attrs = {"Conventions": "CF-1.10", "title": "a relaxation that produced no output (softdrop record-failure)",
             "status": status, "failed": 1, "softdrop_version": __version__,
             "history": history_entry("softdrop record-failure")}
    return xr.Dataset({"converged": converged}, coords=parameter_coords(parameters), attrs=attrs)


def _attr(value):
    import numpy as np

    if isinstance(value, bool):
        return int(value)
    if value is None:
        return "none"
    return value if isinstance(value, (int, float, str, np.number)) else str(value)


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``path`` (netCDF-4) atomically, CF-conform.

    Units in ASCII udunits spelling (``um``, not ``µm``: char attributes, not NC_STRING); string
    variables as variable-length strings; float data variables with NaN as ``_FillValue``,
    coordinates without one (CF); the counts and flags of :data:`INTEGERS` as int32 (with
    ``_FillValue`` :data:`INTEGER_FILL` where a study has NaN gaps), other integers as int32;
    arrays of more than 64 values compressed.
    """
    path = Path(path)
    with atomic_write(path) as tmp:
        to_netcdf(ds, tmp)
    return path


def netcdf_encoding(ds: xr.Dataset) -> dict:
    """The encoding of :func:`write_netcdf` (also makes the units ASCII, in place)."""
    import numpy as np

    encoding = {}
    for name, var in ds.variables.items():
        units = var.attrs.get("units")
        if isinstance(units, str) and "µ" in units:
            var.attrs["units"] = units.replace("µ", "u")
        enc = {}
        if var.dtype == object or var.dtype.kind == "U":
            enc["dtype"] = str
        elif name.removeprefix("opt_") in INTEGERS and var.dtype.kind == "f":  # a study's counts with gaps
            enc.update(dtype="int32", _FillValue=INTEGER_FILL)
        elif var.dtype.kind in "iu" and var.dtype.itemsize > 4:  # CF <= 1.8 knows no 64-bit integers
            enc["dtype"] = "int32"
        elif var.dtype.kind == "f":
            enc["_FillValue"] = None if name in ds.coords else np.nan
            if var.ndim >= 1 and var.size > 64:
                enc.update(zlib=True, complevel=4)
        if enc:
            encoding[name] = enc
    return encoding


def to_netcdf(ds: xr.Dataset, path: str | os.PathLike) -> None:
    """Write ``ds`` to ``path`` as :func:`write_netcdf` does, but in place (for a temporary
    path of :func:`softdrop.core.atomic.atomic_outputs`)."""
    ds.to_netcdf(path, engine="netcdf4", encoding=netcdf_encoding(ds))
