"""Energy minimum over the initial contact-line radius r_x.

The stationary state of a relaxation depends on the initial radius r_x (the contact line is
pinned, see the paper's appendix); the paper computes the stationary energy E for a few r_x
(e.g. 7), fits a 4th-order polynomial and takes its minimum r_x* as the optimised radius. The
energy fitted is the *physical* one, ``energy_physical`` = energy − energy_mesh − energy_barrier: the
liquid's mesh-quality terms and the substrate's orientation barrier are properties of the mesh, not of
the droplet (:mod:`softdrop.solver.model`).
This module does that fit, carefully:

* the polynomial is fitted in scaled variables, x = (r_x − c)/h with c, h the centre and
  half-width of the grid (x ∈ [−1, 1]) and y = (E − E_0)/ΔE with E_0 the lowest and ΔE the range
  of the energies, so the Vandermonde matrix is well conditioned even though E itself is
  dominated by γ_as π L² (≈ 10⁴ fJ while the r_x dependence is ≪ 1 fJ):

      E(r_x) = E_0 + ΔE Σ_k a_k x^k;

* only converged relaxations with finite energy enter;
* the minimum is searched on the closed grid interval only, among the real roots of the
  derivative. If the polynomial's lowest value on the grid lies on its edge, or the fit is
  ill-conditioned or poor, the status says so and no r_x* is used — never a silent
  extrapolation;
* an r_x* that falls between two fitted points with excluded grid points between them is
  interpolated across a gap of the grid, where no relaxation supports the polynomial: the
  status stays ``ok`` (the optimum relaxation there checks it), and ``gap_points`` and the
  message say so.

Status values (:data:`STATUSES`): ``ok``, ``too_few_points``, ``ill_conditioned``,
``no_minimum`` (flat or concave), ``outside_grid``, ``poor_fit``. Only ``ok`` leads to the
optimum relaxation in the workflow. Units: r_x in µm, energies in fJ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from softdrop.core.record import JsonRecord, dataset_variables, variable

STATUSES = ("ok", "too_few_points", "ill_conditioned", "no_minimum", "outside_grid", "poor_fit")

#: the relaxation variable that is fitted (softdrop.core.output.SCALARS)
FITTED_ENERGY = "energy_physical"

_E = "E = E0 + dE * sum_k a_k x**k, x = (r_x - c)/h"


@dataclass
class FitResult(JsonRecord):
    """The fit of E(r_x) of one case; the metadata of a field names its study-dataset variable."""

    status: str = field(default="", metadata=variable(
        "fit_status", None, "status of the energy fit: " + ", ".join(STATUSES)))
    message: str = field(default="", metadata=variable("fit_message", None, "explanation of the fit status"))
    degree: int = 4
    n_points: int = field(default=0, metadata=variable("fit_n_points", "1", "converged relaxations used in the fit"))
    n_excluded: int = 0
    rx_min: float = math.nan
    rx_max: float = math.nan
    rx_opt: float = field(default=math.nan, metadata=variable(
        "rx_opt", "um", "optimised initial radius r_x* (minimum of the fitted energy; NaN unless inside the grid)"))
    energy_opt: float = field(default=math.nan, metadata=variable(
        "energy_opt", "fJ", f"fitted physical energy ({FITTED_ENERGY} = energy - energy_mesh - energy_barrier) at r_x*"))
    inside_grid: bool = field(default=False, metadata=variable(
        "fit_inside_grid", "1", "r_x* lies inside the r_x grid (1) or not (0)"))
    residual: float = field(default=math.nan, metadata=variable(
        "fit_residual", "fJ", "rms residual of the polynomial fit of the physical energy vs r_x"))
    relative_residual: float = field(default=math.nan, metadata=variable(
        "fit_relative_residual", "1", "rms residual of the fit relative to the energy range of the grid"))
    condition: float = field(default=math.nan, metadata=variable(
        "fit_condition", "1", "condition number of the scaled Vandermonde matrix"))
    curvature: float = field(default=math.nan, metadata=variable(
        "fit_curvature", "fJ/um2", "second derivative of the fitted energy at r_x*"))
    gap_points: int = field(default=0, metadata=variable(
        "fit_gap_points", "1", "grid points excluded from the fit (not converged or no energy) between the two "
        "fitted points that bracket r_x*: 0 unless the fit interpolates r_x* across a gap of the grid"))
    coefficients: list[float] = field(default_factory=list, metadata=variable(
        "fit_coefficient", "1", f"scaled polynomial coefficients a_k: {_E} "
        "(fit_energy_offset, fit_energy_scale, fit_rx_center, fit_rx_halfwidth)"))
    rx_center: float = field(default=math.nan, metadata=variable(
        "fit_rx_center", "um", "centre c of the fitted r_x range (x = (r_x - c)/h)"))
    rx_halfwidth: float = field(default=math.nan, metadata=variable(
        "fit_rx_halfwidth", "um", "half-width h of the fitted r_x range (x = (r_x - c)/h)"))
    energy_offset: float = field(default=math.nan, metadata=variable(
        "fit_energy_offset", "fJ", f"energy offset E0 of the fit ({_E})"))
    energy_scale: float = field(default=math.nan, metadata=variable(
        "fit_energy_scale", "fJ", f"energy scale dE of the fit ({_E})"))
    rx_best_grid: float = math.nan
    energy_best_grid: float = math.nan
    rx_used: list[float] = field(default_factory=list)
    energy_used: list[float] = field(default_factory=list)

    def evaluate(self, rx):
        """The fitted energy (fJ) at ``rx`` (µm)."""
        import numpy as np

        x = (np.asarray(rx, dtype=float) - self.rx_center) / self.rx_halfwidth
        return self.energy_offset + self.energy_scale * np.polynomial.Polynomial(self.coefficients)(x)


#: field -> its study-dataset variable (name, units, long_name)
DATASET_VARIABLES = dataset_variables(FitResult)


def fit_energy(
    rx,
    energy,
    converged=None,
    *,
    degree: int = 4,
    min_points: int = 5,
    max_condition: float = 1e6,
    max_relative_residual: float = 0.05,
) -> FitResult:
    """Fit E(r_x) by a polynomial of ``degree`` and locate its minimum inside the grid.

    ``rx`` (µm) and ``energy`` (fJ) are sequences of equal length; ``converged`` (0/1,
    optional) excludes non-converged points. ``rx_opt`` is NaN unless the status is ok or
    poor_fit; the scaled coefficients are those of the module docstring.
    """
    import numpy as np

    rx = np.asarray(rx, dtype=float)
    energy = np.asarray(energy, dtype=float)
    if rx.shape != energy.shape or rx.ndim != 1:
        raise ValueError("rx and energy must be 1-d sequences of equal length")
    use = np.isfinite(rx) & np.isfinite(energy)
    if converged is not None:
        use &= np.asarray(converged, dtype=float) == 1
    n_total, n = int(rx.size), int(use.sum())
    out = FitResult(
        degree=int(degree), n_points=n, n_excluded=n_total - n, coefficients=[math.nan] * (degree + 1),
        rx_min=float(np.nanmin(rx)) if n_total else math.nan, rx_max=float(np.nanmax(rx)) if n_total else math.nan,
        rx_used=[float(v) for v in rx[use]], energy_used=[float(v) for v in energy[use]],
    )
    excluded = f" ({n_total - n} of {n_total} points excluded: not converged or no energy)" if n < n_total else ""
    need = max(int(min_points), degree + 1)
    if n < need:
        return _with_status(out, "too_few_points", f"{n} usable points, the degree-{degree} fit needs at least {need}{excluded}")
    order = np.argsort(rx[use])
    x_data, e_data = rx[use][order], energy[use][order]
    best = int(np.argmin(e_data))
    out.rx_best_grid, out.energy_best_grid = float(x_data[best]), float(e_data[best])
    lo, hi = float(x_data[0]), float(x_data[-1])
    out.rx_min, out.rx_max = lo, hi
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    if not h > 0:
        return _with_status(out, "too_few_points", "all usable points have the same r_x")
    e0, de = float(e_data.min()), float(e_data.max() - e_data.min())
    out.rx_center, out.rx_halfwidth, out.energy_offset, out.energy_scale = c, h, e0, de if de > 0 else 1.0
    if not de > 0:
        return _with_status(out, "no_minimum", f"the energy is the same at every r_x (E = {e0:.10g} fJ){excluded}")
    V = np.vander((x_data - c) / h, degree + 1, increasing=True)
    y = (e_data - e0) / de
    out.condition = float(np.linalg.cond(V))
    coef, *_ = np.linalg.lstsq(V, y, rcond=None)
    out.coefficients = [float(a) for a in coef]
    rms = float(np.sqrt(np.mean((V @ coef - y) ** 2)))
    out.residual, out.relative_residual = rms * de, rms
    if not out.condition <= max_condition:
        return _with_status(out, "ill_conditioned", (
            f"condition number {out.condition:.3g} of the scaled Vandermonde matrix exceeds {max_condition:.3g} "
            f"(r_x points too clustered for degree {degree}){excluded}"))
    out = _locate_minimum(out, np.polynomial.Polynomial(coef), lo, hi, n - (degree + 1), max_relative_residual,
                          excluded)
    if out.inside_grid:
        below, above = x_data[x_data <= out.rx_opt].max(), x_data[x_data >= out.rx_opt].min()
        out.gap_points = int(np.count_nonzero(~use & (rx > below) & (rx < above)))
        if out.gap_points:
            out.message += (f"; r_x* lies between the fitted points {below:.6g} and {above:.6g} µm with "
                            f"{out.gap_points} excluded grid point{'s' if out.gap_points > 1 else ''} between "
                            "them: interpolated across a gap of the grid")
    return out


def _with_status(out: FitResult, status: str, message: str) -> FitResult:
    out.status, out.message = status, message
    return out


def _locate_minimum(out: FitResult, poly, lo, hi, dof, max_relative_residual, excluded) -> FitResult:
    """The lowest interior minimum of ``poly`` on x ∈ (−1, 1), or the status saying why there is none."""
    import numpy as np

    d1, d2 = poly.deriv(1), poly.deriv(2)
    candidates = []
    if out.degree >= 2:
        for root in d1.roots():
            if abs(root.imag) <= 1e-9 * max(1.0, abs(root.real)):
                x = float(root.real)
                if -1.0 < x < 1.0 and d2(x) > 0:
                    candidates.append(x)
    interior = min(candidates, key=poly) if candidates else None
    edge_x = -1.0 if poly(-1.0) <= poly(1.0) else 1.0
    if interior is None or poly(edge_x) < poly(interior):
        side, edge_rx = ("lower", lo) if edge_x < 0 else ("upper", hi)
        if interior is None and all(d2(t) <= 0 for t in np.linspace(-1, 1, 21)):
            return _with_status(out, "no_minimum", f"the fitted energy is concave on the grid (no minimum); lowest at "
                                              f"the {side} edge r_x = {edge_rx:.6g} µm{excluded}")
        return _with_status(out, "outside_grid", (
            f"the energy minimum lies at or beyond the {side} edge of the grid "
            f"(r_x = {edge_rx:.6g} µm; grid {lo:.6g}–{hi:.6g} µm): extend the r_x grid "
            f"{'downwards' if edge_x < 0 else 'upwards'}; not extrapolated{excluded}"))
    c, h, rms = out.rx_center, out.rx_halfwidth, out.relative_residual
    out.rx_opt = float(c + h * interior)
    out.energy_opt = float(out.energy_offset + out.energy_scale * poly(interior))
    out.inside_grid = True
    out.curvature = float(out.energy_scale * d2(interior) / h**2)
    if dof > 0 and rms > max_relative_residual:
        return _with_status(out, "poor_fit", (
            f"rms residual {rms:.3g} of the energy range exceeds {max_relative_residual:.3g}: the energies are "
            f"too noisy for a degree-{out.degree} fit (r_x* = {out.rx_opt:.6g} µm not used){excluded}"))
    note = " (exact interpolation: as many points as coefficients, no residual)" if dof == 0 else ""
    return _with_status(out, "ok", f"r_x* = {out.rx_opt:.6g} µm inside the grid {lo:.6g}–{hi:.6g} µm{note}{excluded}")
