"""The native mapping (shearcal.contact onto pair_style granular) against analytic contact mechanics.

Two-sphere LAMMPS runs: a head-on Hertz collision (duration, restitution) and a loaded contact
rolled at constant rate (EPSD-as-sds torque: slope k_r, cap mu_r r* F_n).
"""


import pytest

from shearcal.core import material as mat
from shearcal.core.contact import epsd_as_sds, pair_coeff
from conftest import run_lammps_script

pytestmark = pytest.mark.lammps

GLASS = mat.Material(youngs_modulus=0.25e9, poisson=0.3, density=2500.0, radius=250e-6, restitution=0.9)

HEADER = """
units si
atom_style sphere
atom_modify map array
boundary p p p
newton off
comm_modify vel yes
region box block -0.005 0.005 -0.005 0.005 -0.005 0.005 units box
create_box 1 box
create_atoms 1 single {x1} 0 0 units box
create_atoms 1 single {x2} 0 0 units box
set type 1 diameter {d}
set type 1 density {rho}
pair_style granular
{coeff}
neighbor 1e-4 bin
"""


def header(x1, x2, coeff):
    return HEADER.format(x1=x1, x2=x2, d=GLASS.diameter, rho=GLASS.density, coeff=coeff)


@pytest.mark.parametrize("restitution", [0.9, 0.5])
def test_hertz_head_on_collision(tmp_path, restitution):
    m = mat.Material(GLASS.youngs_modulus, GLASS.poisson, GLASS.density, GLASS.radius, restitution)
    v = 0.1  # m/s relative impact velocity
    coeff = pair_coeff(m, 0.0, 0.0, engine="native", rolling_model="none", pressure=5000.0)
    t_hertz = mat.hertz_collision_time(m.m_eff, m.E_eff, m.r_eff, v)
    dt = t_hertz / 2000
    gap = 0.2 * m.diameter
    text = header(-0.5 * (m.diameter + gap), 0.5 * (m.diameter + gap), coeff) + f"""
velocity all set 0 0 0
group a id 1
group b id 2
velocity a set {v / 2} 0 0
velocity b set {-v / 2} 0 0
fix 1 all nve/sphere
timestep {dt}
variable dist equal x[2]-x[1]
variable touching equal v_dist<{m.diameter}
fix count all vector 1 v_touching
run {int((gap / v + 3 * t_hertz) / dt)}
variable ncontact equal sum(f_count)
print "RESULT contact_steps $(v_ncontact)"
print "RESULT v_rel_after $(vx[2]-vx[1])"
"""
    res = run_lammps_script(text, tmp_path)
    duration = res["contact_steps"] * dt
    e_measured = res["v_rel_after"] / v
    assert e_measured == pytest.approx(restitution, rel=0.02)
    if restitution >= 0.9:
        # Weak viscoelastic damping: the elastic Hertz duration within 5%.
        assert duration == pytest.approx(t_hertz, rel=0.05)
    else:
        # Strong damping lengthens the contact (here by ~9%), never shortens it.
        assert t_hertz < duration < 1.2 * t_hertz


def test_rolling_torque_saturates_at_mu_r_rstar_fn(tmp_path):
    mu_r, P = 0.2, 5000.0
    sds = epsd_as_sds(GLASS, mu_r, P, eta_r=0.0)
    # Hold the pair at the reference overlap, so F_n and k_r are the ones the mapping assumed.
    delta = sds.overlap
    F_n = mat.hertz_normal_force(GLASS.E_eff, GLASS.r_eff, delta)
    coeff = pair_coeff(GLASS, 0.0, mu_r, engine="native", rolling_model="sds", pressure=P, eta_r=0.0)
    omega = 2.0  # rad/s imposed spin of sphere 2 about y (sphere 1 held still)
    theta_cap = mu_r * GLASS.r_eff * F_n / sds.rolling_stiffness
    dt = 1e-7
    steps_to_cap = theta_cap / omega / dt
    x = 0.5 * (GLASS.diameter - delta)
    text = header(-x, x, coeff) + f"""
group a id 1
group b id 2
timestep {dt}
velocity all set 0 0 0
# fix move holds both centres; it does not integrate omega, so the spin imposed on sphere 2
# stays constant while sphere 1 stays still: the torque on sphere 1 is the rolling torque.
fix hold all move linear 0 0 0
set group b omega 0 {omega} 0
compute tq all property/atom tqy
compute tqa a reduce sum c_tq
variable tq1 equal c_tqa
fix rec all vector 1 v_tq1
run {int(3 * steps_to_cap)}
print "RESULT torque_early $(f_rec[{max(2, int(0.3 * steps_to_cap))}])"
print "RESULT torque_final $(c_tqa)"
"""
    res = run_lammps_script(text, tmp_path)
    cap = mu_r * GLASS.r_eff * F_n
    assert abs(res["torque_final"]) == pytest.approx(cap, rel=0.01)
    # Before the cap the torque is k_r theta with theta = omega t (eq 18-19 at this overlap).
    n_early = max(2, int(0.3 * steps_to_cap))
    assert abs(res["torque_early"]) == pytest.approx(sds.rolling_stiffness * omega * n_early * dt, rel=0.05)
