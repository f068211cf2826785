"""Materials, surface tensions and contact-line constructions of the paper.

Pure functions and immutable records, no finite elements.  Units at the API:

* surface tensions γ in mN/m,
* shear modulus G and bulk modulus K in kPa,
* lengths (H, r_x, droplet radii) in µm, volumes in µm³,
* angles in degrees.

With these units the elasto-capillary length γ/G comes out in µm
(1 mN/m / 1 kPa = 1e-3 N/m / 1e3 N/m² = 1 µm).

Two constructions link the Young angle θ of a large droplet to the three
tensions γ_as (PDMS–air), γ_al (PS–air) and γ_ls (PS–PDMS):

* the *hybrid* (cloaking) construction of the paper, eq. (hybrid):
  γ_al = γ_ls + γ_as together with Young's law γ_ls = γ_as − γ_al cos θ, a
  degenerate Neumann triangle with solid opening angle ϑ_s = 0 and liquid
  angle ϑ_ℓ = 180°;
* the general *Neumann* construction at the same Young angle and a prescribed
  solid opening angle ϑ_s > 0 (appendix "Dependence on Solid Angle").

Angles at the contact line: ϑ_s (solid wedge, between Γ_as and Γ_ls),
ϑ_ℓ (liquid wedge, between Γ_ls and Γ_al) and ϑ_a (air wedge, between Γ_al
and Γ_as) add up to 360°.  Force balance (Neumann's law) gives, e.g.,
γ_al² = γ_as² + γ_ls² + 2 γ_as γ_ls cos ϑ_s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

#: Relative tolerance of the triangle inequalities in :func:`check_neumann`; it
#: lets the degenerate (equality) triangle of the hybrid construction pass.
NEUMANN_RTOL = 1e-12


class NeumannError(ValueError):
    """The surface tensions admit no (stable) Neumann triangle."""


# --------------------------------------------------------------------------
# argument validation shared by the whole package
# --------------------------------------------------------------------------


def _as_float_array(name: str, value) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None


def _first(arr: np.ndarray, mask: np.ndarray) -> float:
    return float(arr if arr.ndim == 0 else arr[mask][0])


def require_positive(name: str, value):
    """Return ``value`` as float (or float array) if it is finite and > 0.

    Raises ``ValueError("<name> must be positive, got …")`` otherwise; used for
    G, K, V, H, r_x, L, … throughout the package.  Arrays are checked
    element-wise and returned as ``numpy.ndarray``.
    """
    arr = _as_float_array(name, value)
    bad = ~(arr > 0)  # also catches NaN
    if np.any(bad):
        raise ValueError(f"{name} must be positive, got {_first(arr, bad)!r}")
    infinite = ~np.isfinite(arr)
    if np.any(infinite):
        raise ValueError(f"{name} must be finite, got {_first(arr, infinite)!r}")
    return float(arr) if arr.ndim == 0 else arr


def require_nonnegative(name: str, value):
    """Like :func:`require_positive` but admitting 0."""
    arr = _as_float_array(name, value)
    bad = ~(arr >= 0) | ~np.isfinite(arr)
    if np.any(bad):
        raise ValueError(
            f"{name} must be non-negative and finite, got {_first(arr, bad)!r}"
        )
    return float(arr) if arr.ndim == 0 else arr


def require_angle(
    name: str,
    value,
    lo: float = 0.0,
    hi: float = 180.0,
    *,
    lo_closed: bool = False,
    hi_closed: bool = False,
):
    """Return the angle ``value`` (degrees) if it lies in the interval lo..hi.

    The interval is open by default, ``(0, 180)`` for a contact angle;
    ``lo_closed``/``hi_closed`` include the end points, e.g. ``[0, 180)`` for
    the solid opening angle ϑ_s.  Arrays are checked element-wise.
    """
    arr = _as_float_array(name, value)
    above = arr >= lo if lo_closed else arr > lo
    below = arr <= hi if hi_closed else arr < hi
    bad = ~(above & below)
    if np.any(bad):
        interval = f"{'[' if lo_closed else '('}{lo:g}, {hi:g}{']' if hi_closed else ')'}"
        raise ValueError(
            f"{name} must be in {interval} degrees, got {_first(arr, bad)!r}"
        )
    return float(arr) if arr.ndim == 0 else arr


# --------------------------------------------------------------------------
# Neumann triangle
# --------------------------------------------------------------------------

_TENSION_NAMES = ("gamma_as", "gamma_al", "gamma_ls")


def _tension_values(tensions) -> tuple[float, float, float]:
    """(γ_as, γ_al, γ_ls) from a :class:`Tensions` or a mapping with those keys."""
    if isinstance(tensions, Mapping):
        missing = [n for n in _TENSION_NAMES if n not in tensions]
        if missing:
            raise ValueError(f"tensions lack {', '.join(missing)}")
        return tuple(tensions[n] for n in _TENSION_NAMES)
    return tuple(getattr(tensions, n) for n in _TENSION_NAMES)


def check_neumann(tensions) -> None:
    """Raise :class:`NeumannError` unless the three tensions form a Neumann triangle.

    ``tensions`` is a :class:`Tensions` or a mapping with the keys
    ``gamma_as``, ``gamma_al``, ``gamma_ls`` (mN/m).  A stable contact line
    needs each tension to be at most the sum of the other two,

        γ_as + γ_ls ≥ γ_al,   γ_al + γ_ls ≥ γ_as,   γ_as + γ_al ≥ γ_ls,

    checked with the relative tolerance :data:`NEUMANN_RTOL` so that the
    degenerate hybrid triangle (equality in the first) passes.  γ_as and γ_al
    must be positive, γ_ls ≥ 0 is admitted (γ_ls = 0 means γ_al = γ_as and a
    completely wetting liquid).  Non-positive or non-finite values raise a
    plain ``ValueError`` naming the parameter.
    """
    gamma_as, gamma_al, gamma_ls = _tension_values(tensions)
    gamma_as = require_positive("gamma_as", gamma_as)
    gamma_al = require_positive("gamma_al", gamma_al)
    gamma_ls = require_nonnegative("gamma_ls", gamma_ls)

    def violated(big: float, small1: float, small2: float) -> bool:
        return big > (small1 + small2) * (1.0 + NEUMANN_RTOL)

    if violated(gamma_al, gamma_as, gamma_ls):
        raise NeumannError(
            f"gamma_al = {gamma_al:g} mN/m exceeds gamma_as + gamma_ls = "
            f"{gamma_as + gamma_ls:g} mN/m: the Neumann triangle condition "
            "gamma_as + gamma_ls >= gamma_al is violated, no stable contact line "
            "exists (the paper's literature values fail this way)"
        )
    if violated(gamma_as, gamma_al, gamma_ls):
        raise NeumannError(
            f"gamma_as = {gamma_as:g} mN/m exceeds gamma_al + gamma_ls = "
            f"{gamma_al + gamma_ls:g} mN/m: the Neumann triangle condition "
            "gamma_al + gamma_ls >= gamma_as is violated (complete wetting, "
            "the liquid spreads)"
        )
    if violated(gamma_ls, gamma_as, gamma_al):
        raise NeumannError(
            f"gamma_ls = {gamma_ls:g} mN/m exceeds gamma_as + gamma_al = "
            f"{gamma_as + gamma_al:g} mN/m: the Neumann triangle condition "
            "gamma_as + gamma_al >= gamma_ls is violated (complete drying)"
        )


class NeumannAngles(NamedTuple):
    """Interior angles (degrees) of the three phases at the contact line."""

    solid: float
    liquid: float
    air: float


def _neumann_angles(gamma_as: float, gamma_al: float, gamma_ls: float) -> NeumannAngles:
    """Opening angles from the tension triangle, accurate also when it is degenerate.

    The phase opposite to the tension γ_x lies between the two interfaces with
    tensions γ_y, γ_z; its opening angle ϑ satisfies
    cos ϑ = (γ_x² − γ_y² − γ_z²) / (2 γ_y γ_z) and sin ϑ = 2A / (γ_y γ_z),
    with A the area of the force triangle, hence
    ϑ = atan2(4A, γ_x² − γ_y² − γ_z²).  A is evaluated with Kahan's formula
    for needle-like triangles, so the nearly degenerate triangles around the
    hybrid construction (ϑ_s ≈ 0) keep full accuracy, unlike arccos.
    """
    x, y, z = sorted((gamma_as, gamma_al, gamma_ls), reverse=True)
    product = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z))
    four_area = math.sqrt(max(product, 0.0))  # < 0 only by round-off (degenerate)

    def opening(g_x: float, g_y: float, g_z: float) -> float:
        return math.degrees(math.atan2(four_area, (g_x - g_y) * (g_x + g_y) - g_z * g_z))

    return NeumannAngles(
        solid=opening(gamma_al, gamma_as, gamma_ls),
        liquid=opening(gamma_as, gamma_al, gamma_ls),
        air=opening(gamma_ls, gamma_as, gamma_al),
    )


# --------------------------------------------------------------------------
# records
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Tensions:
    """The three interfacial tensions (mN/m), validated on construction.

    Attributes: ``gamma_as`` (substrate–air, PDMS–air), ``gamma_al``
    (liquid–air, cloaked PS–air), ``gamma_ls`` (liquid–substrate, PS–PDMS).
    Construction raises :class:`NeumannError` (a ``ValueError``) when the
    values admit no Neumann triangle, see :func:`check_neumann`.
    """

    gamma_as: float
    gamma_al: float
    gamma_ls: float

    def __post_init__(self) -> None:
        check_neumann(self)
        for name in _TENSION_NAMES:  # store plain floats (not numpy scalars, str, …)
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def young_angle(self) -> float:
        """Young's angle θ (degrees): cos θ = (γ_as − γ_ls) / γ_al.

        Evaluated as atan2(sin, cos) with sin θ·γ_al = √((γ_al − d)(γ_al + d)),
        d = γ_as − γ_ls, which stays accurate near 0° and 180°.
        """
        d = self.gamma_as - self.gamma_ls
        sin_term = math.sqrt(max((self.gamma_al - d) * (self.gamma_al + d), 0.0))
        return math.degrees(math.atan2(sin_term, d))

    @property
    def neumann_angles(self) -> NeumannAngles:
        """(ϑ_s, ϑ_ℓ, ϑ_a) in degrees, the solid, liquid and air opening angles.

        They add up to 360°; the hybrid construction gives (0, 180, 180).
        Indeterminate for γ_ls = 0 (the tension-free Γ_ls may point anywhere
        inside the straight angle between Γ_as and Γ_al): raises ``ValueError``.
        """
        if self.gamma_ls == 0.0:
            raise ValueError(
                "Neumann angles are indeterminate for gamma_ls = 0 "
                "(theta_air = 180, theta_solid + theta_liquid = 180)"
            )
        return _neumann_angles(self.gamma_as, self.gamma_al, self.gamma_ls)

    def as_dict(self) -> dict[str, float]:
        """``{"gamma_as": …, "gamma_al": …, "gamma_ls": …}`` (mN/m)."""
        return {name: getattr(self, name) for name in _TENSION_NAMES}


def elastocapillary_length(gamma: float, G: float) -> float:
    """λ_c = γ / G: µm for γ in mN/m and G in kPa (any consistent units otherwise)."""
    return require_positive("gamma", gamma) / require_positive("G", G)


#: The range of R/ℓ = r_x G/γ_al the solver and its presets are validated for (docs/numerics.md):
#: softer, the substrate's K = 1000 G falls far below the droplet's Laplace pressure and the
#: substrate is crushed before it can flow; stiffer, the contact-line elements (∝ ℓ) approach the
#: round-off of the domain's coordinates.
R_OVER_ELL_RANGE = (5e-4, 1e6)


def check_regime(rx: float, ell: float) -> None:
    """Raise ValueError unless R/ℓ = r_x/ℓ lies in :data:`R_OVER_ELL_RANGE` (r_x and ℓ = γ_al/G in µm)."""
    low, high = R_OVER_ELL_RANGE
    ratio = rx / ell
    if not low <= ratio <= high:
        raise ValueError(
            f"R/ℓ = rx·G/gamma_al = {ratio:.3g} (rx = {rx:g} µm, ℓ = {ell:.3g} µm) is outside "
            f"[{low:g}, {high:g}], the range the solver and its mesh presets are validated for"
        )


@dataclass(frozen=True)
class Substrate:
    """A PDMS substrate with its liquid (PS) partner.

    ``G`` is the shear modulus used in the computations (kPa; for SG184 the
    value fitted to the indentation of the largest droplets), ``G_measured``
    the rheometer value (kPa, appendix table), ``H`` the film thickness (µm).
    """

    name: str
    G: float
    G_measured: float
    tensions: Tensions
    H: float = 7.0
    note: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        for name in ("G", "G_measured", "H"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        if not isinstance(self.tensions, Tensions):
            raise ValueError(f"tensions must be a Tensions, got {self.tensions!r}")

    @property
    def young_angle(self) -> float:
        """Young's angle of the substrate's tensions (degrees)."""
        return self.tensions.young_angle

    @property
    def elastocapillary_length(self) -> float:
        """λ_c = γ_al / G in µm (≈ 0.084 µm for SG186, the paper's "80 nm")."""
        return elastocapillary_length(self.tensions.gamma_al, self.G)


# Hybrid-construction tensions of the paper's surface-tension table (right
# column), γ_as = 15 mN/m taken from the literature for PDMS–air.
SUBSTRATES: Mapping[str, Substrate] = MappingProxyType(
    {
        s.name: s
        for s in (
            Substrate(
                name="SG184",
                G=298.0,  # fitted to the largest droplet: 0.5 × measured
                G_measured=595.0,
                tensions=Tensions(gamma_as=15.0, gamma_al=19.2, gamma_ls=4.2),
                note="Sylgard 184; Young angle 55.9 ± 0.3 deg; G fitted = 0.5 G measured",
            ),
            # SG186 droplets stay slightly elliptical; the paper quotes Young
            # angles 52.7° along the *short* axis and 47.0° along the *long*
            # axis, and the table caption says the two tension sets 18.8/17.8 and
            # 3.8/2.8 are based on the shorter/longer axis.  The 47.0° value
            # reproduces 17.8/2.8 exactly; 18.8/3.8 corresponds to 53.4° (the
            # short-axis 52.7° would give 18.7/3.7), and is the set used for the
            # paper's SG186 computations.
            Substrate(
                name="SG186",
                G=224.0,  # fitted value agrees with the measured one
                G_measured=224.0,
                tensions=Tensions(gamma_as=15.0, gamma_al=18.8, gamma_ls=3.8),
                note="Sylgard 186; tensions from the shorter droplet axis",
            ),
            Substrate(
                name="SG186-long",
                G=224.0,
                G_measured=224.0,
                tensions=Tensions(gamma_as=15.0, gamma_al=17.8, gamma_ls=2.8),
                note="Sylgard 186; tensions from the longer droplet axis (47.0 deg)",
            ),
        )
    }
)


def get_substrate(name: str) -> Substrate:
    """The registered substrate ``name`` (exact, else case-insensitive match)."""
    if isinstance(name, str):
        if name in SUBSTRATES:
            return SUBSTRATES[name]
        for key, substrate in SUBSTRATES.items():
            if key.casefold() == name.casefold():
                return substrate
    raise ValueError(
        f"unknown substrate {name!r}; known substrates: {', '.join(SUBSTRATES)}"
    )


class Droplet(NamedTuple):
    """One comparison droplet of the appendix droplet table.

    ``volume`` (µm³) assumes an axisymmetric droplet; ``volume_short_axis``
    (µm³) is the SG186 alternative from the short-axis cross section (None for
    SG184); ``radius`` (µm) is the droplet radius the paper computed.
    """

    substrate: str
    volume: float
    radius: float
    volume_short_axis: float | None = None


#: The six droplets of Fig. "comparison experiment / theory" (appendix table).
DROPLETS: tuple[Droplet, ...] = (
    Droplet("SG184", 20.8, 2.804),
    Droplet("SG184", 2.16, 1.314),
    Droplet("SG184", 0.147, 0.512),
    Droplet("SG186", 15.1, 2.676, 10.61),
    Droplet("SG186", 0.85, 0.975, 0.60),
    Droplet("SG186", 0.042, 0.338, 0.027),
)

#: Literature tensions at 120 °C (table, left column; γ_ls is the middle of the
#: quoted 0–10 mN/m).  Deliberately a read-only mapping and not a
#: :class:`Tensions`: they violate γ_as + γ_ls ≥ γ_al, so ``check_neumann``
#: (and ``Tensions(**LITERATURE_TENSIONS)``) raise :class:`NeumannError`.
LITERATURE_TENSIONS: Mapping[str, float] = MappingProxyType(
    {"gamma_as": 15.0, "gamma_al": 31.0, "gamma_ls": 5.0}
)


# --------------------------------------------------------------------------
# constructions
# --------------------------------------------------------------------------


def hybrid_tensions(theta_young: float, gamma_as: float) -> Tensions:
    """Hybrid (cloaking) construction, the paper's eq. (hybrid).

    γ_al = γ_ls + γ_as and Young's law γ_ls = γ_as − γ_al cos θ give
    γ_al = 2 γ_as / (1 + cos θ).  ``theta_young`` in degrees, 0 < θ < 180;
    ``gamma_as`` in mN/m.  The result is the degenerate Neumann triangle
    ϑ_s = 0, ϑ_ℓ = 180°; it equals ``neumann_tensions(θ, 0, γ_as)`` exactly.
    """
    theta = require_angle("theta_young", theta_young, 0.0, 180.0)
    gamma_as = require_positive("gamma_as", gamma_as)
    c = math.cos(math.radians(theta))
    gamma_al = gamma_as * (2.0 / (1.0 + c))
    return _young_tensions(gamma_as, gamma_al, c)


def neumann_tensions(theta_young: float, theta_s: float, gamma_as: float) -> tuple[float, float]:
    """(γ_ls, γ_al) in mN/m of the Neumann triangle with solid angle ϑ_s at Young angle θ.

    Young's law γ_ls = γ_as − γ_al cos θ fixes the macroscopic angle, the
    solid opening angle ϑ_s the shape of the triangle
    γ_al² = γ_ls² + γ_as² + 2 γ_ls γ_as cos ϑ_s.  With x = γ_al/γ_as,
    c = cos θ, s = sin θ, c_s = cos ϑ_s this is the quadratic

        s² x² + 2c(1 + c_s) x − 2(1 + c_s) = 0,

    whose only positive root, rationalised and written with the half angle
    h = ϑ_s/2 (1 + c_s = 2 cos² h, 1 − c_s = 2 sin² h), is

        x = 2 / (c + √(1 − c² sin² h) / cos h).

    No division by zero at s → 0 or ϑ_s = 0, where it reduces bit for bit to
    the hybrid value x = 2/(1 + c).  The denominator is ≥ 1 + c > 0, and
    γ_ls = γ_as (1 − x c) > 0 analytically for every 0 < θ < 180°.

    ``theta_young`` in (0, 180) degrees, ``theta_s`` in [0, 180) degrees,
    ``gamma_as`` > 0 mN/m.
    """
    theta = require_angle("theta_young", theta_young, 0.0, 180.0)
    theta_s = require_angle("theta_s", theta_s, 0.0, 180.0, lo_closed=True)
    gamma_as = require_positive("gamma_as", gamma_as)
    c = math.cos(math.radians(theta))
    half = math.radians(theta_s) / 2.0
    x = 2.0 / (c + math.sqrt(1.0 - (c * math.sin(half)) ** 2) / math.cos(half))
    tensions = _young_tensions(gamma_as, gamma_as * x, c)
    return tensions.gamma_ls, tensions.gamma_al


def _young_tensions(gamma_as: float, gamma_al: float, cos_theta: float) -> Tensions:
    """Complete (γ_as, γ_al) with Young's law γ_ls = γ_as − γ_al cos θ."""
    gamma_ls = gamma_as - gamma_al * cos_theta
    if gamma_ls < 0.0:  # only by round-off, for θ within ~1e-8 rad of 0
        raise ValueError(
            f"theta_young = {math.degrees(math.acos(cos_theta)):g} deg is too close to 0: "
            f"Young's law gives gamma_ls = {gamma_ls:g} < 0"
        )
    return Tensions(gamma_as=gamma_as, gamma_al=gamma_al, gamma_ls=gamma_ls)


def case_tensions(
    substrate: str | Substrate,
    theta_s: float | None = 0.0,
    gamma_as: float | None = None,
    gamma_al: float | None = None,
    gamma_ls: float | None = None,
) -> Tensions:
    """The tensions (mN/m) of one study case.

    * all three of ``gamma_as``, ``gamma_al``, ``gamma_ls`` given: exactly
      these (``theta_s`` must then be 0 or None: the γ's fix ϑ_s already);
    * none given and ``theta_s`` > 0 (degrees): the Neumann construction at
      the substrate's own Young angle and γ_as, see :func:`neumann_tensions`;
    * none given and ``theta_s`` 0 or None: the substrate's own (hybrid) values.

    Giving only some of the γ's is an error naming the missing ones.  The
    result is a validated :class:`Tensions` (raises :class:`NeumannError`).
    """
    sub = substrate if isinstance(substrate, Substrate) else get_substrate(substrate)
    given = {"gamma_as": gamma_as, "gamma_al": gamma_al, "gamma_ls": gamma_ls}
    missing = [name for name, value in given.items() if value is None]
    theta_s = 0.0 if theta_s is None else require_angle(
        "theta_s", theta_s, 0.0, 180.0, lo_closed=True
    )

    if not missing:
        if theta_s != 0.0:
            raise ValueError(
                f"theta_s = {theta_s:g} cannot be combined with explicit gamma_as, "
                "gamma_al, gamma_ls (they determine the solid angle themselves)"
            )
        return Tensions(**given)
    if len(missing) < len(given):
        raise ValueError(
            f"give all three surface tensions or none; missing {', '.join(missing)}"
        )
    if theta_s > 0.0:
        base = sub.tensions
        gls, gal = neumann_tensions(base.young_angle, theta_s, base.gamma_as)
        return Tensions(gamma_as=base.gamma_as, gamma_al=gal, gamma_ls=gls)
    return sub.tensions
