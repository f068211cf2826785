"""The energy-minimum fit over r_x (softdrop.study.fit): optimum, status, no silent extrapolation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from softdrop.study.fit import DATASET_VARIABLES, STATUSES, FitResult, fit_energy

RX = np.linspace(0.9, 1.1, 7)


def quartic_energy(rx, rx_star=1.02, offset=19733.0):
    d = rx - rx_star
    return offset + 3.0 * d**2 + 0.5 * d**3 + 4.0 * d**4


def test_recovers_the_minimum_inside_the_grid_despite_a_huge_offset():
    res = fit_energy(RX, quartic_energy(RX))
    assert res.status == "ok", res.message
    assert res.inside_grid is True
    assert res.rx_opt == pytest.approx(1.02, abs=1e-8)
    assert res.energy_opt == pytest.approx(19733.0, abs=1e-9)
    assert res.relative_residual < 1e-9
    assert res.condition < 100
    assert res.curvature == pytest.approx(6.0, rel=1e-6)
    assert len(res.coefficients) == 5
    assert res.evaluate(RX) == pytest.approx(quartic_energy(RX), abs=1e-9)
    assert FitResult.from_json(json.loads(json.dumps(res.to_json()))) == res  # JSON round trip


def test_minimum_beyond_the_grid_is_reported_not_extrapolated():
    res = fit_energy(RX, quartic_energy(RX, rx_star=1.3))
    assert res.status == "outside_grid"
    assert math.isnan(res.rx_opt) and res.inside_grid is False
    assert "upper edge" in res.message and "not extrapolated" in res.message
    res = fit_energy(RX, quartic_energy(RX, rx_star=0.7))
    assert res.status == "outside_grid" and "lower edge" in res.message


def test_concave_energy_has_no_minimum():
    res = fit_energy(RX, 100.0 - (RX - 1.0) ** 2)
    assert res.status == "no_minimum" and math.isnan(res.rx_opt)


def test_clustered_points_are_ill_conditioned():
    rx = np.array([1.0, 1.0 + 1e-7, 1.0 + 2e-7, 1.0 + 3e-7, 1.1])
    res = fit_energy(rx, quartic_energy(rx))
    assert res.status == "ill_conditioned" and math.isnan(res.rx_opt)
    assert "condition number" in res.message


def test_non_converged_points_are_excluded_and_too_few_points_reported():
    conv = np.array([1, 0, 0, 1, 1, 0, 1])
    res = fit_energy(RX, quartic_energy(RX), conv)
    assert res.status == "too_few_points"
    assert res.n_points == 4 and res.n_excluded == 3
    conv = np.array([1, 1, 0, 1, 1, 1, 1])
    res = fit_energy(RX, quartic_energy(RX), conv)
    assert res.status == "ok" and "1 of 7 points excluded" in res.message


def test_a_minimum_inside_a_gap_of_excluded_points_is_flagged():
    """r_x* = 1.02 µm lies between RX's 1.0 and 1.033 µm; with those two excluded, the fitted points
    that bracket it are 0.967 and 1.067 µm, and the fit interpolates across the gap."""
    assert RX[3] < 1.02 < RX[4]
    res = fit_energy(RX, quartic_energy(RX), np.array([1, 1, 1, 0, 0, 1, 1]))
    assert res.status == "ok" and res.rx_opt == pytest.approx(1.02, abs=1e-9)  # exact: a quartic through 5 points
    assert res.gap_points == 2 and "0.966667 and 1.06667 µm with 2 excluded grid points" in res.message
    # excluded points away from r_x* leave no gap
    res = fit_energy(RX, quartic_energy(RX), np.array([0, 0, 1, 1, 1, 1, 1]))
    assert res.status == "ok" and res.gap_points == 0 and "gap" not in res.message
    assert fit_energy(RX, quartic_energy(RX)).gap_points == 0


def test_noisy_energies_give_poor_fit():
    noise = np.array([0.0, 0.02, -0.02, 0.02, -0.02, 0.02, 0.0])
    res = fit_energy(RX, quartic_energy(RX) + noise, max_relative_residual=0.05)
    assert res.status == "poor_fit"
    assert math.isfinite(res.rx_opt)  # reported, but the workflow will not relax there


def test_nan_energy_of_a_failed_case_is_ignored():
    e = quartic_energy(RX)
    e[3] = np.nan
    res = fit_energy(RX, e)
    assert res.status == "ok" and res.n_points == 6


#: one input per documented status: (rx, energy, converged)
SCENARIOS = {
    "ok": (RX, quartic_energy(RX), None),
    "too_few_points": (RX, quartic_energy(RX), np.array([1, 0, 0, 1, 1, 0, 1])),
    "ill_conditioned": (np.array([1.0, 1.0 + 1e-7, 1.0 + 2e-7, 1.0 + 3e-7, 1.1]),
                        quartic_energy(np.array([1.0, 1.0 + 1e-7, 1.0 + 2e-7, 1.0 + 3e-7, 1.1])), None),
    "no_minimum": (RX, 100.0 - (RX - 1.0) ** 2, None),
    "outside_grid": (RX, quartic_energy(RX, rx_star=1.3), None),
    "poor_fit": (RX, quartic_energy(RX) + np.array([0.0, 0.02, -0.02, 0.02, -0.02, 0.02, 0.0]), None),
}


def test_every_documented_status_is_reachable_and_described():
    produced = {name: fit_energy(rx, e, conv).status for name, (rx, e, conv) in SCENARIOS.items()}
    assert produced == {name: name for name in SCENARIOS}  # each scenario gives its status
    assert set(produced.values()) == set(STATUSES)  # and together they cover every documented one
    # the dataset variable fit_status explains each of them
    assert all(s in DATASET_VARIABLES["status"]["long_name"] for s in STATUSES)


def test_cli_fits_the_physical_energy_and_warns_loudly(tmp_path, capsys):
    from softdrop.cli import main
    from test_collect import make_case, synthetic_energy

    files = [str(make_case(tmp_path / f"rx{r:.3f}.nc", rx=float(r), rx_star=1.5)) for r in RX]
    out = tmp_path / "fit.json"
    assert main(["fit", "--out", str(out), *files]) == 0
    res = json.loads(out.read_text())
    assert res["status"] == "outside_grid" and len(res["cases"]) == 7
    assert "WARNING: energy fit status outside_grid" in capsys.readouterr().err
    # the fitted energy is energy_physical = energy - energy_mesh, not energy
    assert res["energy"] == "energy_physical"
    assert all(c["energy"] == pytest.approx(synthetic_energy(c["rx"], 1.5), abs=1e-9) for c in res["cases"])
