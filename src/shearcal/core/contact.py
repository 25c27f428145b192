"""The paper's contact law (eqs 7-24) mapped onto LAMMPS ``pair_style granular``.

Normal: ``hertz/material E e nu`` with ``damping coeff_restitution``. LAMMPS's damping prefactor
is sqrt(3/2) 2 sqrt(5/6) |beta| sqrt(m* F_n/delta) = 2 sqrt(5/6) |beta| sqrt(S_n m*), S_n = 2 E* a,
which is the paper's eq 7 with eqs 11-12 (a = sqrt(r* delta)).

Tangential: ``mindlin NULL x_gamma_t mu`` (k_t = 8 G* a, eq 14). The paper's tangential damping
2 sqrt(5/6) beta sqrt(S_t m*) (eq 8) is the normal prefactor times sqrt(S_t/S_n) = sqrt(4 G*/E*),
so x_gamma_t = sqrt(4 G*/E*) (0.907 at nu = 0.3). Differences from LIGGGHTS' Hertz-Mindlin that
LAMMPS cannot express: LAMMPS clips the *total* tangential force (spring + dashpot) at mu F_n and
keeps the dashpot while sliding; LIGGGHTS clips the spring and drops the dashpot while sliding.

Rolling (EPSD, eqs 17-24, f = 1) mapped onto ``rolling sds k_roll gamma_roll mu_roll``. LAMMPS
keeps a rolling displacement xi (a length) integrated from v_roll = R_eff (omega_i - omega_j) x n,
applies a rolling "force" F_r = -k_roll xi - gamma_roll v_roll clipped at mu_roll F_n, and a torque
R_eff n x F_r, with R_eff = r_i r_j/(r_i + r_j) = r*. The torque per relative rotation is therefore
k_roll r*^2 and the cap is mu_roll r* F_n, so

    k_roll = k_r / r*^2,  gamma_roll = C_r / r*^2,  mu_roll = mu_r.

EPSD's k_r = 2.25 k_n mu_r^2 r*^2 (eq 19) follows each contact's overlap (k_n = F_n/delta =
4/3 E* sqrt(r* delta), the Hertz secant stiffness, as in LIGGGHTS); sds's k_roll is a constant.
We evaluate k_r and C_r = eta_r 2 sqrt(I_r k_r) (eqs 22-24) at the mean contact overlap of the
target pressure (phi and C from :data:`REFERENCE_PACKING`). The exact overlap-dependent law is a
plugin's job.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from shearcal.core.material import Material, hertz_overlap, mean_contact_force

# Packing used to estimate the mean contact force at P (Table 5, E = 0.25 GPa: phi, C).
REFERENCE_PACKING = {"solid_fraction": 0.600, "coordination": 4.87}


def tangential_damping_ratio(material: Material) -> float:
    """x_gamma_t = sqrt(S_t / S_n) = sqrt(4 G*/E*) (eqs 8, 12, 14) [1]."""
    return math.sqrt(4.0 * material.G_eff / material.E_eff)


def hertz_secant_stiffness(material: Material, overlap: float) -> float:
    """k_n(delta) = F_n / delta = 4/3 E* sqrt(r* delta) (eq 7 elastic part over delta) [N/m]."""
    return 4.0 / 3.0 * material.E_eff * math.sqrt(material.r_eff * overlap)


def epsd_rolling_stiffness(material: Material, rolling_friction: float, overlap: float) -> float:
    """k_r = 2.25 k_n mu_r^2 r*^2 (eq 19) [N m / rad]."""
    return 2.25 * hertz_secant_stiffness(material, overlap) * rolling_friction**2 * material.r_eff**2


def epsd_rolling_damping(material: Material, rolling_stiffness: float, eta_r: float) -> float:
    """C_r = eta_r 2 sqrt(I_r k_r) (eqs 22-24) [N m s / rad]."""
    return eta_r * 2.0 * math.sqrt(material.rolling_inertia * rolling_stiffness)


def reference_overlap(material: Material, pressure: float) -> float:
    """Hertz overlap at the mean contact force of the target pressure [m]."""
    force = mean_contact_force(
        pressure, REFERENCE_PACKING["solid_fraction"], REFERENCE_PACKING["coordination"], material.diameter
    )
    return hertz_overlap(material.E_eff, material.r_eff, force)


@dataclass(frozen=True)
class SdsRolling:
    """LAMMPS rolling sds coefficients and the paper quantities they came from."""

    k_roll: float  # N/m
    gamma_roll: float  # N s/m
    mu_roll: float  # 1
    rolling_stiffness: float  # k_r, N m/rad
    rolling_damping: float  # C_r, N m s/rad
    overlap: float  # m, overlap at which k_r was evaluated


def epsd_as_sds(
    material: Material, rolling_friction: float, pressure: float, eta_r: float, stiffness_factor: float = 1.0
) -> SdsRolling:
    """EPSD (eqs 19-24) at the reference overlap, converted to LAMMPS sds (see module doc)."""
    overlap = reference_overlap(material, pressure)
    k_r = stiffness_factor * epsd_rolling_stiffness(material, rolling_friction, overlap)
    c_r = epsd_rolling_damping(material, k_r, eta_r)
    r2 = material.r_eff**2
    return SdsRolling(k_r / r2, c_r / r2, rolling_friction, k_r, c_r, overlap)


# Which extra value of the pair style's single() (compute pair/local pN) holds |F_t|: native
# granular's are F_t (1-3), |F_t| (4), rolling torque (5-8), twist (9), x_i - x_j (10-12);
# granular/paper's are F_n, |F_s|, |M_r|, delta (src/lammps_plugins/pair_granular_paper.cpp).
# Both return the normal force as the pair force (fx fy fz).
TANGENTIAL_FORCE_VALUE = {"native": "p4", "plugin": "p2"}


def tangential_force_value(engine: str) -> str:
    """compute pair/local's keyword for the tangential force magnitude of an engine."""
    try:
        return TANGENTIAL_FORCE_VALUE[engine]
    except KeyError:
        raise ValueError(f"unknown contact engine '{engine}'") from None


def pair_style(engine: str, tangential_damping: str = "paper") -> str:
    """The ``pair_style`` line of an engine (see :func:`pair_coeff`)."""
    if engine == "native":
        return "pair_style      granular"
    if engine == "plugin":
        damping = "yes" if tangential_damping == "paper" else "no"
        return f"pair_style      granular/paper tangential_damping {damping}"
    raise ValueError(f"unknown contact engine '{engine}'")


def pair_coeff(
    material: Material,
    sliding_friction: float,
    rolling_friction: float,
    *,
    engine: str,
    rolling_model: str,
    pressure: float,
    eta_r: float = 0.3,
    rolling_stiffness_factor: float = 1.0,
    tangential_damping: str = "paper",
    types: str = "* *",
) -> str:
    """The ``pair_coeff`` line of the paper's contact law for the chosen engine.

    ``plugin``: shearcal's ``granular/paper`` (src/lammps_plugins/README.md), which takes the
    paper's parameters directly and evaluates EPSD/EPSD2/CDT per contact.
    ``native``: LAMMPS ``pair_style granular`` with the mapping in this module's docstring.
    """
    if engine == "plugin":
        model = rolling_model if rolling_friction > 0.0 else "none"
        # k_r is evaluated per contact (eq 19, EPSD; eq 39, EPSD2); kr_factor scales it (knob)
        scaled = f" kr_factor {rolling_stiffness_factor:.10g}" if rolling_stiffness_factor != 1.0 else ""
        return (
            f"pair_coeff {types} {material.youngs_modulus:.10g} {material.poisson:.10g} "
            f"{material.restitution:.10g} {sliding_friction:.10g} {rolling_friction:.10g} {eta_r:.10g} {model}"
            f"{scaled}"
        )
    if engine != "native":
        raise ValueError(f"unknown contact engine '{engine}'")
    normal = f"hertz/material {material.youngs_modulus:.10g} {material.restitution:.10g} {material.poisson:.10g}"
    damping = "damping coeff_restitution"
    if sliding_friction == 0.0:
        tangential = "tangential linear_nohistory 0.0 0.0"
    else:
        x_gamma_t = tangential_damping_ratio(material) if tangential_damping == "paper" else 0.0
        tangential = f"tangential mindlin NULL {x_gamma_t:.10g} {sliding_friction:.10g}"
    rolling = ""
    if rolling_friction > 0.0:
        if rolling_model == "sds":
            sds = epsd_as_sds(material, rolling_friction, pressure, eta_r, rolling_stiffness_factor)
            rolling = f" rolling sds {sds.k_roll:.10g} {sds.gamma_roll:.10g} {sds.mu_roll:.10g}"
        elif rolling_model != "none":
            raise ValueError(f"rolling model '{rolling_model}' needs engine plugin")
    return f"pair_coeff {types} {normal} {damping} {tangential}{rolling}"


def wall_model(material: Material, wall_friction: float, tangential_damping: str = "paper") -> str:
    """The ``fix wall/gran/region ... granular`` model of a smooth wall with friction mu_w.

    The wall has the particle's E and nu (LAMMPS mixes them as for two particles), r* = r_p and
    m* = m_p: native LAMMPS Hertz-Mindlin with the same damping mapping as the bed's native law
    (module docstring); no rolling resistance at the walls. With the plugin engine the bed's
    law is the plugin's and the walls' is this one: LAMMPS clips the total tangential force at
    mu_w F_n and keeps the dashpot while sliding (the plugin drops it), which matters only
    while a contact slides.
    """
    normal = f"hertz/material {material.youngs_modulus:.10g} {material.restitution:.10g} {material.poisson:.10g}"
    if wall_friction == 0.0:
        tangential = "tangential linear_nohistory 0.0 0.0"
    else:
        x_gamma_t = tangential_damping_ratio(material) if tangential_damping == "paper" else 0.0
        tangential = f"tangential mindlin NULL {x_gamma_t:.10g} {wall_friction:.10g}"
    return f"{normal} damping coeff_restitution {tangential}"
