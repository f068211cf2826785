"""The paper's own hypotheses as model options: a spatially varying shear modulus (local
softening near the contact line, or a soft skin layer) and strain-dependent surface energies
(the Shuttleworth effect) on the two solid interfaces.

Pure Python (no DOLFINx): :class:`Softening` and :class:`SurfaceElasticity` validate the case
parameters of :mod:`softdrop.core.registry` and are read by the mesh (refinement where G
varies, :mod:`softdrop.solver.mesh`), the energy (:mod:`softdrop.solver.model`) and the
observables (:mod:`softdrop.solver.observables`). Units: µm, mN/m.

Softening (the paper's "Discussion and Outlook": poroelastic demixing near the TPCL raises the
elastocapillary length locally), in the reference coordinates X = (R, Z):

* ``none``:  G = G₀ (the paper's model);
* ``local``: G(X) = G₀ [1 − (1 − s) exp(−|X − X_c|² / (2 w²))] around the reference contact
  point X_c = (r_x, H), 0 < s ≤ 1, width w (µm);
* ``skin``:  G(X) = G₀ [1 − (1 − s) f(H − Z)], f(d) = ½ [1 − tanh((d − δ)/t)], a layer of depth
  δ below the substrate surface with G = s·G₀, joined to G₀ over the transition width
  t = :data:`SKIN_TRANSITION`·δ (f(0) = 1 − 3e-4 at t = δ/4: the surface itself has s·G₀).

The substrate's bulk modulus follows G locally, K(X) = K₀ G(X)/G₀ (K₀ = ``--K``, default
1000 G₀): the ratio K/G, i.e. the Poisson ratio 0.4995 of the nearly incompressible network,
is the same everywhere. Why not a constant K: the paper's literal energy G/2 tr(FᵀF − I) is not
stress free at F = I (first Piola stress G·I); with K/G fixed, its far-field state is the same
uniform compression λ = K/(K + G) everywhere, so the substrate alone stays at rest, while with
a constant K the non-uniform pre-stress G(X)·I would push the substrate with a spurious body
force −∇G that has nothing to do with the droplet. (The model's K is a near-incompressibility
penalty far below PDMS's real bulk modulus, ~1 GPa, so a "physical" constant K is not on offer
either; a uniform s·G₀ run at its default K = 1000 s G₀ is then the w → ∞ limit of ``local``.)

Surface elasticity (the Shuttleworth effect), per reference area of Γ_as and Γ_ls, in the
surface stretch J_s = |cof(F) N| (deformed over reference area):

    W_ij(J_s) = γ_ij + Υ_ij (J_s − 1) + ½ Λ_ij (J_s − 1)²,

Υ_ij the surface stress of the reference state and Λ_ij the surface elastic modulus (Xu et al.
2017: about 1 mN/m per percent of strain ↔ Λ = 100 mN/m). The surface stress of a state is
dW/dJ_s = Υ_ij + Λ_ij (J_s − 1) (force per deformed length, isotropic because W depends on J_s
only). Υ_ij = γ_ij, Λ_ij = 0 gives W_ij = γ_ij J_s, the paper's model exactly; Γ_al keeps
γ_al J_s (a liquid). W must stay positive over the stretches a state reaches: checked on the
relaxed state (:meth:`SurfaceElasticity.check_positive`), a state where it is not is reported
as failed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from softdrop.core.materials import require_positive

#: softening profiles (the ``softening`` case parameter)
PROFILES = ("none", "local", "skin")
#: transition width of the skin layer in units of its depth δ (module docstring)
SKIN_TRANSITION = 0.25
#: the solid interfaces that carry W_ij(J_s)
SOLID_INTERFACES = ("as", "ls")


def _finite(name: str, value) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return x


def check_profile(name: str, value) -> str:
    if value not in PROFILES:
        raise ValueError(f"{name} must be one of {', '.join(PROFILES)}, got {value!r}")
    return str(value)


def check_fraction(name: str, value) -> float:
    """0 < s ≤ 1."""
    x = _finite(name, value)
    if not 0.0 < x <= 1.0:
        raise ValueError(f"{name} must lie in (0, 1] (the softened over the bulk shear modulus), got {x:g}")
    return x


@dataclass(frozen=True)
class Softening:
    """The shear-modulus profile G(X)/G₀ (module docstring); lengths in µm.

    Attributes:
        profile: ``none``, ``local`` or ``skin``.
        s: G/G₀ at the softest point, 0 < s ≤ 1.
        w: width of the local softening (µm; ``local``).
        delta: depth of the skin layer (µm; ``skin``).
    """

    profile: str = "none"
    s: float = 1.0
    w: float | None = None
    delta: float | None = None

    def __post_init__(self):
        check_profile("softening", self.profile)
        check_fraction("softening_s", self.s)
        if self.profile == "local":
            if self.w is None:
                raise ValueError("softening_w (the width w of the local softening, µm) is required with softening local")
            require_positive("softening_w", self.w)
        if self.profile == "skin":
            if self.delta is None:
                raise ValueError("skin_depth (the depth δ of the soft skin layer, µm) is required with softening skin")
            require_positive("skin_depth", self.delta)

    @property
    def active(self) -> bool:
        """G varies in space (so the model needs the profile, and the mesh refines where it varies)."""
        return self.profile != "none"

    @property
    def uniform(self) -> bool:
        """G = G₀ everywhere: no profile, or s = 1 (the paper's model)."""
        return self.profile == "none" or self.s == 1.0

    @property
    def transition(self) -> float | None:
        """Transition width t of the skin layer (µm)."""
        return SKIN_TRANSITION * self.delta if self.profile == "skin" else None

    def factor(self, R, Z, contact_point, math_module=math):
        """G/G₀ at reference points (R, Z) (floats or arrays; ``math_module`` numpy or ufl)."""
        m = math_module
        if self.profile == "none":
            return 1.0 + 0.0 * R
        rx, H = contact_point
        if self.profile == "local":
            shape = m.exp(-((R - rx) ** 2 + (Z - H) ** 2) / (2 * self.w**2))
        else:
            shape = 0.5 * (1 - m.tanh(((H - Z) - self.delta) / self.transition))
        return 1 - (1 - self.s) * shape

    def provenance(self) -> dict[str, object]:
        """What the mesh refinement depends on (stored in the mesh file, checked on reading)."""
        return {"softening": self.profile, "softening_w": self.w if self.profile == "local" else None,
                "skin_depth": self.delta if self.profile == "skin" else None}


@dataclass(frozen=True)
class InterfaceElasticity:
    """W(J_s) = γ + Υ (J_s − 1) + ½ Λ (J_s − 1)² of one solid interface (mN/m)."""

    gamma: float
    upsilon: float
    Lambda: float = 0.0

    def __post_init__(self):
        for name in ("gamma", "upsilon", "Lambda"):
            _finite(name, getattr(self, name))

    @property
    def constant_tension(self) -> bool:
        """W = γ J_s, the paper's interface energy."""
        return self.upsilon == self.gamma and self.Lambda == 0.0

    def energy(self, J):
        s = J - 1
        return self.gamma + self.upsilon * s + 0.5 * self.Lambda * s * s

    def stress(self, J):
        """Surface stress dW/dJ_s (mN/m)."""
        return self.upsilon + self.Lambda * (J - 1)

    def minimum_on(self, J_low: float, J_high: float) -> tuple[float, float]:
        """(min W, J_s where it is attained) over [J_low, J_high]."""
        candidates = [J_low, J_high]
        if self.Lambda > 0:
            J_star = 1 - self.upsilon / self.Lambda
            if J_low < J_star < J_high:
                candidates.append(J_star)
        values = [(self.energy(J), J) for J in candidates]
        return min(values)


@dataclass(frozen=True)
class SurfaceElasticity:
    """W_as and W_ls of one case (module docstring)."""

    as_: InterfaceElasticity
    ls: InterfaceElasticity

    @classmethod
    def create(cls, tensions, upsilon_as=None, upsilon_ls=None, Lambda_as=None, Lambda_ls=None):
        """Υ defaults to the case's γ, Λ to 0 (the paper's model)."""
        def one(gamma, upsilon, Lambda):
            return InterfaceElasticity(gamma, gamma if upsilon is None else float(upsilon),
                                       0.0 if Lambda is None else float(Lambda))

        return cls(one(tensions.gamma_as, upsilon_as, Lambda_as), one(tensions.gamma_ls, upsilon_ls, Lambda_ls))

    def __getitem__(self, key: str) -> InterfaceElasticity:
        return {"as": self.as_, "ls": self.ls}[key]

    @property
    def constant_tension(self) -> bool:
        return self.as_.constant_tension and self.ls.constant_tension

    def check_positive(self, stretch_ranges: dict[str, tuple[float, float]]) -> str | None:
        """None if W_ij > 0 over the reached range [J_min, J_max] of each solid interface (an
        interface with γ = Υ = Λ = 0 carries no energy and passes), else the reason."""
        for key, (low, high) in stretch_ranges.items():
            e = self[key]
            if e.gamma == e.upsilon == e.Lambda == 0.0:
                continue
            if not low > 0:  # J_s = |dx/dS| r/R: negative where the deformed interface has crossed the axis
                return (f"Gamma_{key} crossed the symmetry axis or folded: surface stretch J_s = {low:.4g} <= 0 "
                        f"(stretches reached: [{low:.4g}, {high:.4g}]); an inverted interface is no physical state")
            w, J = e.minimum_on(low, high)
            if not w > 0:
                return (f"surface energy W_{key}(J_s) = {w:.4g} mN/m <= 0 at J_s = {J:.4g} (stretches reached on "
                        f"Gamma_{key}: [{low:.4g}, {high:.4g}]; gamma = {e.gamma:g}, upsilon = {e.upsilon:g}, "
                        f"Lambda = {e.Lambda:g} mN/m)")
        return None

    def attributes(self) -> dict[str, float]:
        return {"upsilon_as": self.as_.upsilon, "upsilon_ls": self.ls.upsilon,
                "Lambda_as": self.as_.Lambda, "Lambda_ls": self.ls.Lambda}
