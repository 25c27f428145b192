"""Tests for the granular/paper LAMMPS pair-style plugin (src/lammps_plugins).

The plugin is built once per session via src/lammps_plugins/build.sh and the
raw `lmp` binary of the LAMMPS wheel is driven through subprocess.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.lammps

from shearcal.core.lammps_env import build_plugin, lammps_environment, lmp_binary, mpirun_binary

LMP = lmp_binary()
MPIRUN = mpirun_binary()

# material / geometry shared by the tests
E_MOD, NU, RHO, DIAM = 0.25e9, 0.3, 2500.0, 0.0005


def _env() -> dict:
    return lammps_environment()


@pytest.fixture(scope="session")
def plugin_so() -> str:
    """The plugin built from the current sources (src/lammps_plugins/build.sh)."""
    return str(build_plugin())


def run_lmp(workdir: Path, script: str, nprocs: int = 1, name: str = "in.lmp") -> str:
    inp = workdir / name
    inp.write_text(script)
    cmd = [str(LMP), "-in", inp.name, "-log", "none", "-nocite"]
    if nprocs > 1:
        cmd = [str(MPIRUN), "-np", str(nprocs)] + cmd
    proc = subprocess.run(
        cmd, cwd=workdir, env=_env(), capture_output=True, text=True, timeout=120
    )
    if proc.returncode != 0 or "ERROR" in proc.stdout:
        raise RuntimeError(f"LAMMPS failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-2000:]}")
    return proc.stdout


def read_dump(path: Path) -> np.ndarray:
    return np.loadtxt(path, skiprows=9, ndmin=2)


HEADER = """
units si
atom_style sphere
atom_modify map array
newton off
comm_modify vel yes
"""

# ---------------------------------------------------------------------------
# analytic helpers


def estar(E=E_MOD, nu=NU):
    return E / (2.0 * (1.0 - nu * nu))


def gstar(E=E_MOD, nu=NU):
    return E / (4.0 * (2.0 - nu) * (1.0 + nu))


def sphere_mass(d=DIAM, rho=RHO):
    return rho * math.pi * d**3 / 6.0


# ---------------------------------------------------------------------------
# (1) Hertz head-on collision


def test_hertz_head_on(tmp_path, plugin_so):
    v0, e, dt = 0.1, 0.9, 1e-9
    script = HEADER + f"""
boundary f f f
plugin load {plugin_so}
region box block -0.002 0.002 -0.002 0.002 -0.002 0.002
create_box 1 box
create_atoms 1 single -0.000251 0 0
create_atoms 1 single 0.000251 0 0
set type 1 diameter {DIAM} density {RHO}
velocity all set 0 0 0
set atom 1 vx {v0 / 2}
set atom 2 vx {-v0 / 2}
pair_style granular/paper
pair_coeff * * {E_MOD} {NU} {e} 0.5 0.1 0.3 epsd
neighbor 0.0001 bin
fix 1 all nve/sphere
timestep {dt}
variable d equal x[2]-x[1]
variable v equal vx[2]-vx[1]
variable s equal step
fix p all print 1 "${{s}} ${{d}} ${{v}}" file traj.txt screen no
thermo 10000
run 60000
"""
    run_lmp(tmp_path, script)
    data = np.loadtxt(tmp_path / "traj.txt", comments="#")
    gap = data[:, 1]
    vrel = data[:, 2]
    in_contact = gap < DIAM
    assert in_contact.any() and not in_contact[-1]
    duration = in_contact.sum() * dt
    e_meas = vrel[-1] / (-vrel[0])

    m = sphere_mass()
    mstar, rstar = m / 2.0, DIAM / 4.0
    t_hertz = 2.9432 * (15.0 * mstar / (16.0 * estar() * math.sqrt(rstar))) ** 0.4 * v0 ** (-0.2)
    assert abs(e_meas - e) / e < 0.02, (e_meas, e)
    assert abs(duration - t_hertz) / t_hertz < 0.05, (duration, t_hertz)


# ---------------------------------------------------------------------------
# dense sheared packing shared by (2) and the 2-rank check


@pytest.fixture(scope="session")
def packing_data(tmp_path_factory) -> Path:
    """Deterministic (serially generated) dense, slightly overlapping fcc-like packing."""
    wd = tmp_path_factory.mktemp("packing")
    a = DIAM * math.sqrt(2.0) * 0.995
    script = HEADER + f"""
boundary p p p
lattice fcc {a}
region box prism 0 4 0 4 0 3 0 0 0 units lattice
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.000003 0.000003 0.000003 4711 units box
variable rdm atom {DIAM}*(0.97+0.03*random(0,1,1234))
set group all diameter v_rdm
set type 1 density {RHO}
write_data pack.data
"""
    run_lmp(wd, script)
    return wd / "pack.data"


def shear_script(data: Path, pair_lines: str, nsteps: int, dump: str, plugin_so: str) -> str:
    return HEADER + f"""
boundary p p p
read_data {data}
plugin load {plugin_so}
{pair_lines}
neighbor 0.00005 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all deform 1 xy erate 200.0 remap v
timestep 2e-8
thermo_style custom step press pxy
thermo {nsteps}
run {nsteps}
write_dump all custom {dump} id x y z vx vy vz omegax omegay omegaz modify format float %.17g sort id
"""


def _compare_states(a: np.ndarray, b: np.ndarray, box: float = 0.002):
    assert a.shape == b.shape and np.all(a[:, 0] == b[:, 0])
    dpos = np.abs(a[:, 1:4] - b[:, 1:4]).max() / box
    dvel = np.abs(a[:, 4:7] - b[:, 4:7]).max() / np.abs(b[:, 4:7]).max()
    dome = np.abs(a[:, 7:10] - b[:, 7:10]).max() / np.abs(b[:, 7:10]).max()
    return dpos, dvel, dome


def test_cross_validation_native_granular(tmp_path, plugin_so, packing_data):
    """rolling none, no tangential damping: must reproduce native pair granular."""
    mu, e = 0.5, 0.7
    paper = (
        "pair_style granular/paper tangential_damping no fncrit abs\n"
        f"pair_coeff * * {E_MOD} {NU} {e} {mu} 0.0 0.0 none"
    )
    native = (
        "pair_style granular\n"
        f"pair_coeff * * hertz/material {E_MOD} {e} {NU} damping coeff_restitution "
        f"tangential mindlin NULL 0.0 {mu} rolling none"
    )
    out_p = run_lmp(tmp_path, shear_script(packing_data, paper, 1000, "paper.txt", plugin_so), name="in.p")
    out_n = run_lmp(tmp_path, shear_script(packing_data, native, 1000, "native.txt", plugin_so), name="in.n")
    a, b = read_dump(tmp_path / "paper.txt"), read_dump(tmp_path / "native.txt")
    dpos, dvel, dome = _compare_states(a, b)
    assert dpos < 1e-10 and dvel < 1e-8 and dome < 1e-8, (dpos, dvel, dome)
    # the packing must actually be loaded and sheared (virial via ev_tally_xyz)
    press = [float(l.split()[1]) for l in out_p.splitlines() if l.strip().startswith("1000 ")]
    press_n = [float(l.split()[1]) for l in out_n.splitlines() if l.strip().startswith("1000 ")]
    assert press and press[0] > 100.0
    assert press[0] == pytest.approx(press_n[0], rel=1e-8)


@pytest.mark.parametrize("roll", ["epsd", "cdt"])
def test_two_rank_consistency(tmp_path, plugin_so, packing_data, roll):
    pair = f"pair_style granular/paper\npair_coeff * * {E_MOD} {NU} 0.7 0.5 0.1 0.3 {roll}"
    run_lmp(tmp_path, shear_script(packing_data, pair, 1000, "np1.txt", plugin_so), name="in.1")
    run_lmp(tmp_path, shear_script(packing_data, pair, 1000, "np2.txt", plugin_so), nprocs=2, name="in.2")
    dpos, dvel, dome = _compare_states(read_dump(tmp_path / "np1.txt"), read_dump(tmp_path / "np2.txt"))
    assert dpos < 1e-10 and dvel < 1e-8 and dome < 1e-8, (dpos, dvel, dome)


@pytest.mark.parametrize("roll", ["cdt", "none"])
def test_uniform_and_per_type_kernels_identical(tmp_path, plugin_so, packing_data, roll):
    """One coefficient set for all type pairs runs the kernel vectorized across contacts;
    different sets per type pair run it contact by contact.  Here the type pairs differ
    only in a coefficient the model ignores (eta_r for cdt, mu_r/eta_r for none), so the
    physics is the same and the two paths must agree bit for bit."""
    two_types = f"read_data {packing_data} extra/atom/types 1\nset type 1 type/fraction 2 0.5 4242"
    uni = f"pair_style granular/paper\npair_coeff * * {E_MOD} {NU} 0.7 0.5 0.1 0.3 {roll}"
    per = (
        "pair_style granular/paper\n"
        f"pair_coeff 1 1 {E_MOD} {NU} 0.7 0.5 0.1 0.3 {roll}\n"
        f"pair_coeff 1 2 {E_MOD} {NU} 0.7 0.5 0.1 0.6 {roll}\n"
        f"pair_coeff 2 2 {E_MOD} {NU} 0.7 0.5 0.1 0.9 {roll}"
    )
    for tag, pair in (("uni", uni), ("per", per)):
        script = shear_script(packing_data, pair, 500, f"{tag}.txt", plugin_so)
        script = script.replace(f"read_data {packing_data}", two_types)
        run_lmp(tmp_path, script, name=f"in.{tag}")
    a, b = read_dump(tmp_path / "uni.txt"), read_dump(tmp_path / "per.txt")
    assert a.shape == b.shape and np.abs(a[:, 4:7]).max() > 0.0
    assert np.array_equal(a, b)


# ---------------------------------------------------------------------------
# (3) rolling torque under imposed relative rotation


def two_spheres(plugin_so, delta: float, rolling_args: str, omegas_z: tuple[float, float]) -> str:
    """Two equal spheres on the x axis at overlap delta, spinning about z, mu = 0 (so that the
    only torque is the rolling one); rolling_args = "mu_r eta_r model [kr_factor f]"."""
    x = (DIAM - delta) / 2.0
    return HEADER + f"""
boundary f f f
plugin load {plugin_so}
region box block -0.002 0.002 -0.002 0.002 -0.002 0.002
create_box 1 box
create_atoms 1 single {-x} 0 0
create_atoms 1 single {x} 0 0
set type 1 diameter {DIAM} density {RHO}
velocity all set 0 0 0
set atom 1 omega 0 0 {omegas_z[0]}
set atom 2 omega 0 0 {omegas_z[1]}
pair_style granular/paper
pair_coeff * * {E_MOD} {NU} 0.9 0.0 {rolling_args}
neighbor 0.0001 bin
"""


def _imposed_rolling(tmp_path, plugin_so, roll, mur, etar, w, steps, dt=1e-6, delta=1e-6, coeff_extra="",
                     omegas=None):
    """Two fixed spheres (no time integration) with imposed omega_z on atom 1.
    mu = 0, so the only torque is the rolling resistance torque. ``steps`` are the cumulative
    step counts at which the torques are dumped; ``omegas`` (optional) the omega_z imposed from
    the previous dump to each one (default: w throughout)."""
    dumps = []
    runs = ""
    done = 0
    for k, n in enumerate(steps):
        if omegas is not None:
            runs += f"set atom 1 omega 0 0 {omegas[k]}\n"
        runs += f"run {n - done}\nwrite_dump all custom t{k}.txt id tqx tqy tqz modify format float %.17g sort id\n"
        dumps.append(tmp_path / f"t{k}.txt")
        done = n
    script = two_spheres(plugin_so, delta, f"{mur} {etar} {roll}{coeff_extra}", (w, 0.0)) + f"""
timestep {dt}
thermo 100000
{runs}
"""
    run_lmp(tmp_path, script)
    tq = [read_dump(p) for p in dumps]
    rstar = DIAM / 4.0
    a = math.sqrt(rstar * delta)
    fn = 4.0 / 3.0 * estar() * a * delta
    kn = fn / delta
    return tq, rstar, fn, kn, a


def test_epsd_torque_saturates(tmp_path, plugin_so):
    mur, w, dt = 0.1, 10.0, 1e-6
    steps = [100, 20000]
    tq, rstar, fn, kn, a = _imposed_rolling(tmp_path, plugin_so, "epsd", mur, 0.0, w, steps, dt)
    kr = 2.25 * kn * mur**2 * rstar**2
    mmax = mur * rstar * fn
    assert kr * w * dt * steps[0] < mmax  # first sample is in the elastic regime
    # elastic, incremental: M = -k_r * w * dt * nsteps (setup step does not increment)
    assert tq[0][0, 3] == pytest.approx(-kr * w * dt * steps[0], rel=1e-9)
    assert tq[0][1, 3] == pytest.approx(+kr * w * dt * steps[0], rel=1e-9)
    # saturated at mu_r r* F_n
    assert tq[1][0, 3] == pytest.approx(-mmax, rel=1e-9)
    assert tq[1][1, 3] == pytest.approx(mmax, rel=1e-9)
    assert np.abs(tq[1][:, 1:3]).max() < 1e-12 * mmax


def test_epsd_damping_and_epsd2(tmp_path, plugin_so):
    mur, etar, w, dt = 0.1, 0.3, 10.0, 1e-6
    m = sphere_mass()
    i_r = 1.0 / (2.0 / (1.4 * m * (DIAM / 2) ** 2))
    tq, rstar, fn, kn, a = _imposed_rolling(tmp_path, plugin_so, "epsd", mur, etar, w, [50, 20000], dt)
    kr = 2.25 * kn * mur**2 * rstar**2
    cr = etar * 2.0 * math.sqrt(i_r * kr)
    assert tq[0][0, 3] == pytest.approx(-kr * w * dt * 50 - cr * w, rel=1e-9)
    assert tq[1][0, 3] == pytest.approx(-mur * rstar * fn - cr * w, rel=1e-9)  # f = 1 at the limit
    # EPSD2: k_r = k_t r*^2
    tq2, *_ = _imposed_rolling(tmp_path, plugin_so, "epsd2", mur, 0.0, w, [5], dt)
    kr2 = 8.0 * gstar() * a * rstar**2
    assert tq2[0][0, 3] == pytest.approx(-min(kr2 * w * dt * 5, mur * rstar * fn), rel=1e-9)


def test_epsd_unloading_and_reversal_follow_elastic_plastic_path(tmp_path, plugin_so):
    """Roll past saturation, then reverse: the torque unloads along the same slope k_r (the
    spring keeps its clipped value, no memory of the plastic rolling), crosses zero and
    saturates at the opposite limit."""
    mur, w, dt = 0.1, 10.0, 1e-6
    # cumulative dump steps and the omega imposed before each
    steps = [20000, 20100, 20000 + 2 * 20000, 20000 + 3 * 20000]
    omegas = [w, -w, -w, w]
    tq, rstar, fn, kn, a = _imposed_rolling(tmp_path, plugin_so, "epsd", mur, 0.0, w, steps, dt, omegas=omegas)
    kr = 2.25 * kn * mur**2 * rstar**2
    mmax = mur * rstar * fn
    assert kr * w * dt * 100 < mmax  # 100 reversed steps stay elastic
    assert tq[0][0, 3] == pytest.approx(-mmax, rel=1e-9)  # loaded to the limit (plastic)
    # 100 steps after reversal: unloaded elastically by k_r w dt per step from the limit
    assert tq[1][0, 3] == pytest.approx(-mmax + kr * w * dt * 100, rel=1e-9)
    # long after reversal: the opposite limit, then back again
    assert tq[2][0, 3] == pytest.approx(+mmax, rel=1e-9)
    assert tq[3][0, 3] == pytest.approx(-mmax, rel=1e-9)
    for t in tq:  # action = reaction
        assert t[1, 3] == pytest.approx(-t[0, 3], rel=1e-12)


@pytest.mark.parametrize("roll", ["epsd", "epsd2"])
def test_kr_factor_scales_stiffness_not_limit(tmp_path, plugin_so, roll):
    """pair_coeff ... kr_factor f (the rolling-stiffness knob): slope x f, same torque limit."""
    mur, w, dt, n = 0.1, 10.0, 1e-6, 5
    base, rstar, fn, kn, a = _imposed_rolling(tmp_path, plugin_so, roll, mur, 0.0, w, [n, 40000], dt)
    (tmp_path / "f").mkdir()
    scaled, *_ = _imposed_rolling(tmp_path / "f", plugin_so, roll, mur, 0.0, w, [n, 40000], dt,
                                  coeff_extra=" kr_factor 0.1")
    assert abs(base[0][0, 3]) < mur * rstar * fn  # elastic at the first dump
    assert scaled[0][0, 3] == pytest.approx(0.1 * base[0][0, 3], rel=1e-9)
    assert scaled[1][0, 3] == pytest.approx(base[1][0, 3], rel=1e-12) == -mur * rstar * fn


@pytest.mark.parametrize("etar", [0.0, 0.3])
def test_free_rolling_oscillation_decays_at_the_dashpot_rate(tmp_path, plugin_so, etar):
    """Two spheres held in place (forces zeroed) but free to spin, started counter-rotating
    below the torque limit: the relative angle theta obeys I_red theta'' = -k_r theta - C_r theta'
    with I_red = I/2 (I = 0.4 m r^2) and C_r = 2 eta_r sqrt(I_r k_r), I_r = 1.4 m r^2 / 2 (eq 22-23).
    The relative spin decays as exp(-C_r t / (2 I_red)) at the damped frequency."""
    delta, dt, mur, w0 = 1e-6, 1e-7, 0.1, 50.0
    nsteps = 8000
    script = two_spheres(plugin_so, delta, f"{mur} {etar} epsd", (w0, -w0)) + f"""
fix 1 all nve/sphere
fix 2 all setforce 0.0 0.0 0.0
timestep {dt}
dump d all custom 1 w.dump id omegaz
dump_modify d sort id format float %.17g
thermo 100000
run {nsteps}
"""
    run_lmp(tmp_path, script)
    lines = (tmp_path / "w.dump").read_text().splitlines()
    starts = [i + 1 for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")]
    om = np.array([[float(lines[i].split()[1]), float(lines[i + 1].split()[1])] for i in starts])
    wrel = om[:, 0] - om[:, 1]
    t = np.arange(len(wrel)) * dt
    m = sphere_mass()
    rstar = DIAM / 4.0
    a = math.sqrt(rstar * delta)
    kn = 4.0 / 3.0 * estar() * a
    kr = 2.25 * kn * mur**2 * rstar**2
    i_red = 0.4 * m * (DIAM / 2) ** 2 / 2.0
    cr = 2.0 * etar * math.sqrt(0.7 * m * (DIAM / 2) ** 2 * kr)
    assert kr * 2 * w0 * math.sqrt(i_red / kr) < mur * rstar * fn_of(delta)  # never saturates
    omega0 = math.sqrt(kr / i_red)
    sigma = cr / (2.0 * i_red)
    omega_d = math.sqrt(omega0**2 - sigma**2)
    # half-periods from the zero crossings of the relative spin
    s = np.sign(wrel)
    idx = np.flatnonzero(s[1:] != s[:-1])
    tc = t[idx] - wrel[idx] * (t[idx + 1] - t[idx]) / (wrel[idx + 1] - wrel[idx])
    half = np.diff(tc)
    assert len(half) >= 3
    assert np.mean(half) == pytest.approx(math.pi / omega_d, rel=2e-3)
    # decay of the extremes between crossings: |w| peaks shrink by exp(-sigma pi/omega_d)
    peaks = np.array([np.abs(wrel[i:j]).max() for i, j in zip(idx[:-1], idx[1:])])
    ratios = peaks[1:] / peaks[:-1]
    assert np.all(ratios == pytest.approx(math.exp(-sigma * math.pi / omega_d), rel=5e-3, abs=2e-4))
    if etar == 0.0:
        assert np.all(np.abs(ratios - 1.0) < 1e-3)  # undamped: no loss


def fn_of(delta: float) -> float:
    """Hertz normal force of two equal spheres at overlap delta (eq 9)."""
    a = math.sqrt(DIAM / 4.0 * delta)
    return 4.0 / 3.0 * estar() * a * delta


def test_no_memory_growth_over_long_sheared_run(tmp_path, plugin_so, packing_data):
    """40k steps of a sheared packing, with contacts made and broken and the neighbour lists
    rebuilt throughout: the dynamically allocated memory (LAMMPS 'info memory', from malloc)
    stops growing once the history arrays have their working size."""
    chunks = 20
    body = "".join("run 2000\ninfo memory\n" for _ in range(chunks))
    script = HEADER + f"""
boundary p p p
read_data {packing_data}
plugin load {plugin_so}
pair_style granular/paper
pair_coeff * * {E_MOD} {NU} 0.7 0.5 0.1 0.3 epsd
neighbor 0.00002 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all deform 1 xy erate 2000.0 remap v
timestep 2e-8
thermo 2000
{body}
"""
    out = run_lmp(tmp_path, script)
    import re

    mem = [float(v) for v in re.findall(r"Total dynamically allocated memory: ([0-9.eE+-]+) Mbyte", out)]
    assert len(mem) == chunks
    builds = [int(v) for v in re.findall(r"Neighbor list builds = (\d+)", out)]
    assert sum(builds) > 50  # the history really was re-gathered many times
    settled = mem[chunks // 4:]
    # 'info memory' prints 4 significant digits (10 kB here); a leak of even 10 bytes per
    # contact per rebuild (~1000 contacts x ~650 rebuilds after the first quarter) is 6.5 MB
    assert max(settled) - min(settled) <= 0.05, mem


@pytest.mark.parametrize("w", [10.0, -7.0])
def test_cdt_torque_constant(tmp_path, plugin_so, w):
    mur = 0.1
    tq, rstar, fn, kn, a = _imposed_rolling(tmp_path, plugin_so, "cdt", mur, 0.0, w, [1, 500])
    expected = -math.copysign(mur * rstar * fn, w)
    for t in tq:
        assert t[0, 3] == pytest.approx(expected, rel=1e-12)
        assert t[1, 3] == pytest.approx(-expected, rel=1e-12)


# ---------------------------------------------------------------------------
# (4) loaded rolling spring crossing a periodic boundary (pair order swap)


def _crossing_run(tmp_path, plugin_so, vx, nprocs=1, tag="a", pair_lines=None):
    """Two touching spheres with a loaded rolling spring, translated across the periodic box.

    ``pair_lines`` replaces the plugin's pair style (tests/test_native_rolling_swap.py runs the
    same experiment through native pair granular).
    """
    w0, delta = 10.0, 2e-6
    x = (DIAM - delta) / 2.0
    if pair_lines is None:
        pair_lines = f"""plugin load {plugin_so}
pair_style granular/paper
pair_coeff * * {E_MOD} {NU} 0.9 0.0 1.0 0.0 epsd"""
    script = HEADER + f"""
boundary p p p
region box block -0.001 0.001 -0.001 0.001 -0.001 0.001
create_box 1 box
create_atoms 1 single {-x} 0 0
create_atoms 1 single {x} 0 0
set type 1 diameter {DIAM} density {RHO}
velocity all set {vx} 0 0
set atom 1 omega 0 0 {w0}
{pair_lines}
neighbor 0.0001 bin
neigh_modify delay 0 every 1 check yes
atom_modify sort 10 0.0005
fix 1 all nve/sphere
fix 2 all setforce 0 0 0
dump d all custom 10 w_{tag}.dump id x omegaz
dump_modify d sort id format float %.17g
timestep 1e-6
thermo 100000
run 3000
"""
    run_lmp(tmp_path, script, nprocs=nprocs, name=f"in.{tag}")
    rows = []
    lines = (tmp_path / f"w_{tag}.dump").read_text().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            a1 = lines[k + 9].split()
            a2 = lines[k + 10].split()
            rows.append([step, float(a1[2]), float(a2[2]), float(a2[1])])
    return np.array(rows), w0


def test_rolling_spring_survives_periodic_swap(tmp_path, plugin_so):
    ref, w0 = _crossing_run(tmp_path, plugin_so, 0.0, tag="ref")
    mov, _ = _crossing_run(tmp_path, plugin_so, 2.0, tag="mov")
    par, _ = _crossing_run(tmp_path, plugin_so, 2.0, nprocs=2, tag="par")
    # the moving pair really wrapped around the periodic box (several times)
    assert np.any(np.diff(mov[:, 3]) < -0.0015)
    # the spring is loaded and restoring: the relative rotation rate oscillates
    # between about +w0 and -w0 (equal inertia, total angular momentum conserved)
    wrel = ref[:, 1] - ref[:, 2]
    assert wrel.min() < -0.9 * w0 and wrel.max() > 0.9 * w0
    assert np.allclose(ref[:, 1] + ref[:, 2], w0, rtol=1e-9)
    # no energy injection (a wrongly signed history after the swap would pump energy)
    ekin = mov[:, 1] ** 2 + mov[:, 2] ** 2
    assert ekin.max() <= w0**2 * 1.05
    # translating / crossing the boundary / changing rank does not change the rotation
    scale = w0
    assert np.abs(mov[:, 1:3] - ref[:, 1:3]).max() < 1e-8 * scale
    assert np.abs(par[:, 1:3] - ref[:, 1:3]).max() < 1e-8 * scale


# ---------------------------------------------------------------------------
# restart: pair coefficients + per-atom contact history are written and restored


def test_restart_continuation(tmp_path, plugin_so, packing_data):
    common = """
neighbor 0.00005 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
timestep 2e-8
thermo 500
"""
    dump = "write_dump all custom {f} id x y z vx vy vz omegax omegay omegaz modify format float %.17g sort id\n"
    s1 = HEADER + f"""
boundary p p p
read_data {packing_data}
plugin load {plugin_so}
pair_style granular/paper
pair_coeff * * {E_MOD} {NU} 0.7 0.5 0.1 0.3 epsd
""" + common + "run 500\nwrite_restart r.restart\nrun 500\n" + dump.format(f="A.txt")
    s2 = f"""
plugin load {plugin_so}
newton off
read_restart r.restart
comm_modify vel yes
""" + common + "run 500\n" + dump.format(f="B.txt")
    run_lmp(tmp_path, s1, name="in.r1")
    run_lmp(tmp_path, s2, name="in.r2")
    dpos, dvel, dome = _compare_states(read_dump(tmp_path / "A.txt"), read_dump(tmp_path / "B.txt"))
    assert dpos < 1e-12 and dvel < 1e-10 and dome < 1e-10, (dpos, dvel, dome)


def test_pair_local_contact_data_reproduce_the_virial_pressure(tmp_path, plugin_so, packing_data):
    """Per-contact output (compute pair/local through single()): normal force p1, tangential
    force magnitude p2, rolling torque p3, overlap p4, the force vector on i p5-p7, with the
    branch vector. With F_t normal to the branch vector, Tr(sigma) V = sum over contacts of
    |l| F_n, the trace of the virial that compute pressure gets from the force loop, and the
    whole tensor is sum l (x) F: both must agree to round-off."""
    # No dashpots (e = 1, no tangential damping, eta_r = 0): single() sees the end-of-step
    # velocities, the force loop the half-step ones, so only the elastic law is comparable to
    # round-off; and the limits below then hold exactly, contact by contact.
    script = shear_script(packing_data, f"pair_style granular/paper tangential_damping no\n"
                          f"pair_coeff * * {E_MOD} {NU} 1.0 0.5 0.1 0.0 epsd", 600, "state.txt", plugin_so)
    script += """
compute pl all pair/local dist dx dy dz p1 p2 p3 p4 p5 p6 p7
compute prs all pressure NULL virial
variable ptr equal c_prs[1]+c_prs[2]+c_prs[3]
dump dl all local 1 contacts.txt c_pl[1] c_pl[2] c_pl[3] c_pl[4] c_pl[5] c_pl[6] c_pl[7] c_pl[8] c_pl[9] c_pl[10] c_pl[11]
dump_modify dl format float %.17g
fix out all print 1 "$(v_ptr:%.17g) $(vol:%.17g) $(c_prs[1]:%.17g) $(c_prs[2]:%.17g) $(c_prs[3]:%.17g) $(c_prs[4]:%.17g) $(c_prs[5]:%.17g) $(c_prs[6]:%.17g)" file p.txt screen no
run 1
"""
    run_lmp(tmp_path, script)
    # the last dump (the step after setup: its histories were updated by that step's force loop)
    lines = (tmp_path / "contacts.txt").read_text().splitlines()
    last = max(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ENTRIES"))
    c = np.array([[float(v) for v in ln.split()] for ln in lines[last + 1:]])
    ptr, vol, *tensor = np.loadtxt(tmp_path / "p.txt", ndmin=2)[-1]
    touching = c[:, 7] > 0  # overlap p4 > 0 (pair/local also lists near, non-touching pairs)
    assert touching.sum() > 30
    dist, branch, fn, ft, mr = c[:, 0], c[:, 1:4], c[:, 4], c[:, 5], c[:, 6]
    assert np.allclose(np.linalg.norm(branch, axis=1), dist, rtol=1e-12)
    assert np.all(fn[~touching] == 0) and np.all(ft[~touching] == 0)
    # the Coulomb and rolling limits hold contact by contact (mu 0.5; mu_r 0.1, r* <= d/4)
    fcrit = np.maximum(fn[touching], 0.0)
    assert np.all(ft[touching] <= 0.5 * fcrit * (1 + 1e-9))
    assert np.all(mr[touching] <= 0.1 * (DIAM / 4) * fcrit * (1 + 1e-9))
    assert (ft[touching] >= 0.5 * fcrit * (1 - 1e-9)).any()  # some contacts do slide
    trace = np.sum(dist * fn) / vol
    assert trace == pytest.approx(ptr, rel=1e-9)
    # the force vector: its normal part is fn along the branch, its tangential part ft
    force = c[:, 8:11]
    unit = branch / dist[:, None]
    along = np.sum(force * unit, axis=1)
    assert np.allclose(along[touching], fn[touching], rtol=1e-9, atol=1e-12 * np.abs(fn).max())
    tangential = np.linalg.norm(force - along[:, None] * unit, axis=1)
    assert np.allclose(tangential[touching], ft[touching], rtol=1e-7, atol=1e-9 * np.abs(fn).max())
    # and the whole virial tensor (xx yy zz xy xz yz) is sum l (x) F over contacts / V
    virial = np.einsum("ci,cj->ij", branch, force) / vol
    ours = [virial[0, 0], virial[1, 1], virial[2, 2], virial[0, 1], virial[0, 2], virial[1, 2]]
    assert np.allclose(ours, tensor, rtol=1e-9, atol=1e-9 * abs(ptr))


def test_global_virial_is_bitwise_that_of_ev_tally(tmp_path, plugin_so, packing_data):
    """The force loop sums the global virial itself (no ev_tally_xyz call per contact) unless a
    per-atom tally is asked for. With compute stress/atom beside it every step, the loop takes
    the ev_tally_xyz path: the pressure tensor must be the same to the last bit either way."""
    pair = "pair_style granular/paper\npair_coeff * * {} {} 0.7 0.5 0.1 0.3 epsd".format(E_MOD, NU)
    cols = " ".join(f"$(c_prs[{k}]:%.17g)" for k in range(1, 7))

    def run(name, extra):
        script = shear_script(packing_data, pair, 200, f"{name}.txt", plugin_so) + f"""
compute prs all pressure NULL virial
{extra}
fix out all print 1 "{cols}" file {name}.p screen no
run 200
"""
        run_lmp(tmp_path, script, name=f"in.{name}")
        return np.loadtxt(tmp_path / f"{name}.p", ndmin=2)

    inline = run("inline", "")
    tally = run("tally", "compute sa all stress/atom NULL virial\ncompute ssum all reduce sum c_sa[1]\n"
                         "fix keep all ave/time 1 1 1 c_ssum")
    assert inline.shape == tally.shape and inline.shape[0] > 150
    assert np.abs(inline[:, :3]).min() > 0  # a loaded packing
    np.testing.assert_array_equal(inline, tally)


@pytest.mark.parametrize("extra, words", [(" kr_factor 0", "kr_factor must be > 0"),
                                          (" stiffness 2", "Unknown granular/paper pair_coeff keyword")])
def test_bad_rolling_stiffness_factor_is_a_lammps_error(tmp_path, plugin_so, extra, words):
    with pytest.raises(RuntimeError, match=words):
        run_lmp(tmp_path, two_spheres(plugin_so, 1e-6, f"0.1 0.0 epsd{extra}", (0.0, 0.0)) + "run 0\n")
