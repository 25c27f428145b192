"""Contact-mechanics formulas of the paper, one function each, with the paper's equation number.

Angus et al. (2020), Powder Technology 372, 290-304: "eq N" below refers to that paper.
Everything is SI. The functions take plain floats (or numpy arrays) so that tests can check them
against hand numbers; :class:`Material` bundles a monodisperse material from the config.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# Coefficient of the Hertz collision time, t = 2.9432 (15 m*/(16 E* sqrt(r*)))^(2/5) v^(-1/5)
# (Johnson 1985; the paper's eq 33 is this formula for two identical spheres).
HERTZ_DURATION_COEFFICIENT = 2.9432


def particle_mass(density: float, radius: float) -> float:
    """Mass of a sphere, m = rho 4/3 pi r^3 [kg]."""
    return density * 4.0 / 3.0 * math.pi * radius**3


def sphere_moment_of_inertia(mass: float, radius: float) -> float:
    """Moment of inertia of a solid sphere, I = 2/5 m r^2 [kg m^2]."""
    return 0.4 * mass * radius**2


def effective_radius(radius_i: float, radius_j: float) -> float:
    """1/r* = 1/r_i + 1/r_j (eq 10) [m]."""
    return radius_i * radius_j / (radius_i + radius_j)


def effective_mass(mass_i: float, mass_j: float) -> float:
    """m* = m_i m_j / (m_i + m_j) (eq 15) [kg]."""
    return mass_i * mass_j / (mass_i + mass_j)


def effective_youngs_modulus(E_i: float, nu_i: float, E_j: float, nu_j: float) -> float:
    """1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j (eq 9) [Pa]."""
    return 1.0 / ((1.0 - nu_i**2) / E_i + (1.0 - nu_j**2) / E_j)


def effective_shear_modulus(E_i: float, nu_i: float, E_j: float, nu_j: float) -> float:
    """1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j (eq 13, Mindlin) [Pa].

    The OCR of the paper prints (2+nu)(1-nu); the Mindlin form used by LIGGGHTS, LAMMPS and
    Di Renzo & Di Maio (the paper's ref. 17) is (2-nu)(1+nu), i.e. (2-nu)/G with G = E/(2(1+nu)).
    """
    return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / E_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / E_j)


def damping_beta(restitution: float) -> float:
    """beta = ln(e) / sqrt(ln^2(e) + pi^2) (eq 11), <= 0 [1]."""
    log_e = math.log(restitution)
    return log_e / math.sqrt(log_e**2 + math.pi**2)


def hertz_stiffness(E_eff: float, r_eff: float) -> float:
    """k_n = 4/3 E* sqrt(r*) (eq 16), so that F_n = k_n delta^(3/2) [N m^-3/2]."""
    return 4.0 / 3.0 * E_eff * math.sqrt(r_eff)


def hertz_normal_force(E_eff: float, r_eff: float, overlap: float) -> float:
    """Elastic Hertz force k_n delta^(3/2) (eq 7, elastic part) [N]."""
    return hertz_stiffness(E_eff, r_eff) * overlap**1.5


def hertz_overlap(E_eff: float, r_eff: float, normal_force: float) -> float:
    """Overlap that carries a given elastic normal force, inverse of eq 7 [m]."""
    return (normal_force / hertz_stiffness(E_eff, r_eff)) ** (2.0 / 3.0)


def normal_contact_stiffness(E_eff: float, r_eff: float, overlap: float) -> float:
    """S_n = 2 E* sqrt(r* delta) = dF_n/d delta (eq 12) [N/m]."""
    return 2.0 * E_eff * math.sqrt(r_eff * overlap)


def tangential_contact_stiffness(G_eff: float, r_eff: float, overlap: float) -> float:
    """S_t = 8 G* sqrt(r* delta) (eq 14), the Mindlin tangential stiffness [N/m]."""
    return 8.0 * G_eff * math.sqrt(r_eff * overlap)


def hertz_collision_time(m_eff: float, E_eff: float, r_eff: float, impact_velocity: float) -> float:
    """Duration of an elastic Hertz collision at relative normal velocity v [s].

    t = 2.9432 (5 m* / (4 k_n))^(2/5) v^(-1/5) with k_n from eq 16; for two identical spheres this
    is the paper's eq 33.
    """
    k_n = hertz_stiffness(E_eff, r_eff)
    return HERTZ_DURATION_COEFFICIENT * (5.0 * m_eff / (4.0 * k_n)) ** 0.4 * impact_velocity ** (-0.2)


def characteristic_velocity(shear_rate: float, diameter: float) -> float:
    """v0 = gamma_dot d_p (eq 34) [m/s]."""
    return shear_rate * diameter


def binary_collision_time(
    youngs_modulus: float, poisson: float, density: float, radius: float, velocity: float
) -> float:
    """t_bc = 2.943 (5 sqrt(2) pi rho (1-nu^2) / (4 E))^(2/5) r_p / v0^(1/5) (eq 33) [s].

    Evaluated through :func:`hertz_collision_time` for two identical spheres (same formula).
    """
    m = particle_mass(density, radius)
    return hertz_collision_time(
        effective_mass(m, m),
        effective_youngs_modulus(youngs_modulus, poisson, youngs_modulus, poisson),
        effective_radius(radius, radius),
        velocity,
    )


def rayleigh_time(youngs_modulus: float, poisson: float, density: float, radius: float) -> float:
    """Rayleigh wave time T_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766), G = E/(2(1+nu)) [s]."""
    shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson))
    return math.pi * radius * math.sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766)


def inertial_number(shear_rate: float, mass: float, length: float, pressure: float) -> float:
    """I = gamma_dot sqrt(m_p / (L P)) (eq 27) [1].

    The paper writes L = d_p; its tabulated I (Table 3) use L = r_p. Call with either.
    """
    return shear_rate * math.sqrt(mass / (length * pressure))


def literature_inertial_number(inertial_eq27: float) -> float:
    """The granular-rheology literature's I = gamma_dot d_p sqrt(rho/P) from the paper's eq 27,
    I = gamma_dot sqrt(m_p/(d_p P)) = sqrt(pi/6) gamma_dot d_p sqrt(rho/P) [1]."""
    return inertial_eq27 / math.sqrt(math.pi / 6.0)


def shear_rate_for_inertial_number(inertial: float, mass: float, length: float, pressure: float) -> float:
    """Inverse of eq 27: the shear rate that gives inertial number I [1/s]."""
    return inertial / math.sqrt(mass / (length * pressure))


def mean_contact_force(pressure: float, solid_fraction: float, coordination: float, diameter: float) -> float:
    """Mean normal contact force carried at mean pressure P [N].

    From eq 25-26 with branch length d_p: P = phi C <F_n> / (pi d_p^2) (monodisperse spheres,
    kinetic part neglected), so <F_n> = pi d_p^2 P / (phi C).
    """
    return math.pi * diameter**2 * pressure / (solid_fraction * coordination)


def hertz_elastic_energy(normal_force: float, overlap: float) -> float:
    """Elastic energy stored in a Hertz contact [J]: integral of F d(delta) = 2/5 F delta (eq 9)."""
    return 0.4 * normal_force * overlap


def mean_contact_overlap(
    pressure: float, solid_fraction: float, coordination: float, diameter: float, E_eff: float, r_eff: float
) -> float:
    """Hertz overlap at the mean contact force of pressure P [m]."""
    return hertz_overlap(E_eff, r_eff, mean_contact_force(pressure, solid_fraction, coordination, diameter))


@dataclass(frozen=True)
class Material:
    """A monodisperse particle material (Table 2) with derived contact properties."""

    youngs_modulus: float  # Pa
    poisson: float  # 1
    density: float  # kg/m3
    radius: float  # m
    restitution: float  # 1

    @property
    def diameter(self) -> float:
        return 2.0 * self.radius

    @property
    def mass(self) -> float:
        return particle_mass(self.density, self.radius)

    @property
    def moment_of_inertia(self) -> float:
        return sphere_moment_of_inertia(self.mass, self.radius)

    @property
    def r_eff(self) -> float:
        return effective_radius(self.radius, self.radius)

    @property
    def m_eff(self) -> float:
        return effective_mass(self.mass, self.mass)

    @property
    def E_eff(self) -> float:
        return effective_youngs_modulus(self.youngs_modulus, self.poisson, self.youngs_modulus, self.poisson)

    @property
    def G_eff(self) -> float:
        return effective_shear_modulus(self.youngs_modulus, self.poisson, self.youngs_modulus, self.poisson)

    @property
    def rolling_inertia(self) -> float:
        """I_r = [1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2)]^-1 (eq 24) [kg m^2]."""
        one = self.moment_of_inertia + self.mass * self.radius**2
        return 1.0 / (2.0 / one)

    def binary_collision_time(self, shear_rate: float) -> float:
        """t_bc at v0 = gamma_dot d_p (eqs 33-34) [s]."""
        return binary_collision_time(
            self.youngs_modulus, self.poisson, self.density, self.radius,
            characteristic_velocity(shear_rate, self.diameter),
        )

    def rayleigh_time(self) -> float:
        return rayleigh_time(self.youngs_modulus, self.poisson, self.density, self.radius)
