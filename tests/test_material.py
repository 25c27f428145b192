"""Formulas against the paper's hand numbers (Tables 3 and 5) and textbook limits."""

import math

import pytest

from shearcal.core import material as mat

GLASS = dict(poisson=0.3, density=2500.0, radius=250e-6, restitution=0.9)


@pytest.mark.parametrize("row", range(3))
def test_binary_collision_time_matches_table5(paper, row):
    entry = paper["table5_youngs_modulus"][row]
    m = mat.Material(youngs_modulus=entry["E_GPa"] * 1e9, **GLASS)
    t_bc = m.binary_collision_time(paper["hss_common"]["chosen"]["gamma_dot"])
    assert t_bc == pytest.approx(entry["t_bc"], rel=0.01)


@pytest.mark.parametrize("row", range(3))
def test_inertial_number_matches_table3_with_particle_radius(paper, row):
    entry = paper["table3_shear_rate"][row]
    m = mat.Material(youngs_modulus=0.025e9, **GLASS)
    P = paper["hss_common"]["pressure_objective"]
    # The paper's tabulated I use r_p (see paper_reference.yaml); eq 27 as written uses d_p.
    assert mat.inertial_number(entry["gamma_dot"], m.mass, m.radius, P) == pytest.approx(entry["I"], rel=0.01)
    with_dp = mat.inertial_number(entry["gamma_dot"], m.mass, m.diameter, P)
    assert with_dp == pytest.approx(entry["I"] / math.sqrt(2.0), rel=0.01)


def test_shear_rate_inverts_inertial_number():
    m = mat.Material(youngs_modulus=0.25e9, **GLASS)
    gd = mat.shear_rate_for_inertial_number(1e-3, m.mass, m.diameter, 5000.0)
    assert mat.inertial_number(gd, m.mass, m.diameter, 5000.0) == pytest.approx(1e-3, rel=1e-12)


def test_effective_properties_of_identical_spheres():
    E, nu = 0.25e9, 0.3
    assert mat.effective_youngs_modulus(E, nu, E, nu) == pytest.approx(E / (2 * (1 - nu**2)))
    assert mat.effective_shear_modulus(E, nu, E, nu) == pytest.approx(E / (4 * (2 - nu) * (1 + nu)))
    assert mat.effective_radius(1.0, 1.0) == 0.5
    assert mat.effective_mass(2.0, 2.0) == 1.0


def test_damping_beta_limits():
    assert mat.damping_beta(1.0) == 0.0
    assert mat.damping_beta(0.9) == pytest.approx(math.log(0.9) / math.sqrt(math.log(0.9) ** 2 + math.pi**2))
    assert mat.damping_beta(1e-9) < -0.98


def test_hertz_overlap_inverts_force():
    m = mat.Material(youngs_modulus=0.25e9, **GLASS)
    F = mat.hertz_normal_force(m.E_eff, m.r_eff, 1e-6)
    assert mat.hertz_overlap(m.E_eff, m.r_eff, F) == pytest.approx(1e-6)
    # S_n = dF/d delta (eq 12)
    h = 1e-12
    dF = (mat.hertz_normal_force(m.E_eff, m.r_eff, 1e-6 + h) - mat.hertz_normal_force(m.E_eff, m.r_eff, 1e-6 - h)) / (2 * h)
    assert mat.normal_contact_stiffness(m.E_eff, m.r_eff, 1e-6) == pytest.approx(dF, rel=1e-5)


def test_mean_contact_force_hand_number():
    # P = phi C <F> / (pi d^2): 5 kPa, phi 0.6, C 4.87, d 0.5 mm -> 1.344 mN (by hand)
    assert mat.mean_contact_force(5000.0, 0.6, 4.87, 5e-4) == pytest.approx(1.3439e-3, rel=1e-3)


def test_rayleigh_time_hand_number():
    # G = E/2.6 = 96.15 MPa; pi r sqrt(rho/G) / (0.1631*0.3 + 0.8766) = 4.327 us (by hand)
    assert mat.rayleigh_time(0.25e9, 0.3, 2500.0, 250e-6) == pytest.approx(4.327e-6, rel=1e-3)


def test_project_tables_agree_with_the_shared_transcription(paper):
    """data/reference is the project's copy; where shared/ sits beside the clone, it agrees."""
    from conftest import SHARED_REFERENCE
    from shearcal.core.config import read_yaml

    if not SHARED_REFERENCE.exists():
        pytest.skip("no shared/ transcription beside this clone")
    shared = read_yaml(SHARED_REFERENCE)
    for table in ("table3_shear_rate", "table4_particle_number", "table5_youngs_modulus"):
        assert paper[table] == shared[table], table
