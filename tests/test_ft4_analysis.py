"""FT4 analysis layer: torque method (eqs 1-2, 29-32), coarse-graining (eqs 25, 35, 36) and the
flow-state detector (issue 13), on synthetic data with known answers."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

from shearcal.core import material as mat
from shearcal.ft4 import coarse_grain as cg
from shearcal.ft4 import flow_state as fs
from shearcal.ft4 import torque_method as tm

R_C, R_I, R_E, D_P = 0.024, 0.003, 0.025, 0.5e-3  # the FT4 (paper section 2.2) and glass beads


# ---------------------------------------------------------------- torque method


def test_eq31_is_the_uniform_shear_stress_over_the_disc():
    torque = 0.01
    tau = tm.shear_stress_from_torque(torque, R_C)
    assert tau == pytest.approx(1.5 * torque / (math.pi * R_C**3))  # eq 31 as printed
    assert tau == pytest.approx(345.4, abs=0.1)  # hand number
    # the torque of that stress, uniform over the disc 0..R_c and over the annulus R_i..R_c
    assert quad(lambda r: tau * r * 2 * math.pi * r, 0, R_C)[0] == pytest.approx(torque)
    tau_annulus = tm.shear_stress_from_torque(torque, R_C, R_I)
    assert quad(lambda r: tau_annulus * r * 2 * math.pi * r, R_I, R_C)[0] == pytest.approx(torque)
    assert tau_annulus / tau - 1 == pytest.approx((R_I / R_C) ** 3 / (1 - (R_I / R_C) ** 3))  # 0.2 %


def test_eq30_normal_stress_and_the_cup_radius():
    force = 5000.0 * math.pi * R_C**2
    assert tm.normal_stress_from_force(force, R_C) == pytest.approx(5000.0)
    # the same base force read over the cup's area: 8.5 % lower
    assert tm.normal_stress_from_force(force, R_E) == pytest.approx(5000.0 * (R_C / R_E) ** 2)


def test_eq29_shear_rate_and_the_papers_inertial_number_at_3_rpm():
    omega = tm.angular_velocity_from_rpm(3.0)
    assert omega == pytest.approx(0.314159, rel=1e-5)
    out = tm.cell_inertial_numbers(omega, R_C, 10 * D_P, mat.particle_mass(2500.0, D_P / 2), D_P / 2, 5000.0)
    assert out["shear_rate"] == pytest.approx(0.754, abs=1e-3)  # Omega R_c / (2 * 10 d_p)
    # the paper: "For Omega = 3 RPM, I is equal to 3e-4" (its tables use eq 27 with r_p)
    assert 2.5e-4 < out["inertial_number_rp"] < 3.5e-4
    assert out["inertial_number_dp"] == pytest.approx(out["inertial_number_rp"] / math.sqrt(2))


def test_ring_torque_of_a_uniform_and_a_linear_shear_stress():
    """Uniform tau over the disc carries eq 31's 2/3 pi R^3 tau, on any rings; tau = a rho carries
    pi a R^4 / 2 in the limit of fine rings; empty rings carry nothing."""
    R, tau = 0.005, 1234.0
    for n in (1, 3, 40):
        edges = np.linspace(0.0, R, n + 1)
        assert tm.ring_torque(np.full(n, tau), edges) == pytest.approx(2 / 3 * math.pi * R ** 3 * tau, rel=1e-12)
    edges = np.linspace(0.0, R, 2001)
    mid = 0.5 * (edges[1:] + edges[:-1])
    assert tm.ring_torque(1e6 * mid, edges) == pytest.approx(math.pi * 1e6 * R ** 4 / 2, rel=1e-5)
    assert tm.ring_torque(np.array([np.nan, 10.0]), np.array([0.0, 1.0, 2.0])) == pytest.approx(2 * math.pi / 3 * 10 * 7)
    with pytest.raises(ValueError):
        tm.ring_torque(np.ones(3), np.linspace(0, 1, 3))


def test_torque_weighted_mean_weights_outer_rings_by_rho_squared():
    """A uniform field is its own mean; sigma = a rho has the torque-weighted mean 3 a R / 4
    (int a rho^3 / int rho^2), not the area mean 2 a R / 3; NaN rings are left out."""
    R = 2.0
    edges = np.linspace(0.0, R, 4001)
    mid = 0.5 * (edges[1:] + edges[:-1])
    assert tm.torque_weighted_mean(np.full(4000, 7.0), edges) == pytest.approx(7.0)
    assert tm.torque_weighted_mean(3.0 * mid, edges) == pytest.approx(0.75 * 3.0 * R, rel=1e-6)
    assert tm.torque_weighted_mean(np.array([np.nan, 5.0]), np.array([0.0, 1.0, 2.0])) == pytest.approx(5.0)


def test_torque_budget_of_a_uniform_shear_zone():
    """A uniform shear zone whose tau carries the whole plane torque: fraction 1 and the
    torque-weighted local mu* is tau/sigma; half the torque reads a fraction of 0.5."""
    from shearcal.ft4.analysis import torque_budget

    R, tau, sigma = 0.005, 1500.0, 5000.0
    edges = np.linspace(0.0, R, 5)
    prof = xr.Dataset({"shear_stress_theta_z": ("rho", np.full(4, tau)), "normal_stress_zz": ("rho", np.full(4, sigma))})
    torque = 2 / 3 * math.pi * R ** 3 * tau
    b = torque_budget(prof, edges, torque, R, plane_shear_stress=tau)
    assert b["shear_zone_torque_fraction"] == pytest.approx(1.0)
    assert b["local_torque_weighted_mu_star"] == pytest.approx(tau / sigma)
    assert b["torque_method_weighted_sigma_mu_star"] == pytest.approx(tau / sigma)
    assert b["torque_weighted_sigma_zz_Pa"] == pytest.approx(sigma)
    assert torque_budget(prof, edges, 2 * torque, R, 2 * tau)["shear_zone_torque_fraction"] == pytest.approx(0.5)


def test_bulk_friction_by_the_torque_method_on_a_correlated_series():
    rng = np.random.default_rng(4)
    time = np.arange(0.0, 7.0, 1e-3)  # the paper's 7 s, 2 s discarded
    sigma0, mu0 = 5000.0, 0.42
    noise = np.convolve(rng.normal(0, 1, len(time)), np.ones(50) / 50, mode="same")  # correlated
    normal_force = sigma0 * math.pi * R_C**2 * (1 + 0.02 * noise)
    torque = mu0 * sigma0 * math.pi * R_C**3 / 1.5 * (1 + 0.1 * noise)
    torque[time < 2.0] *= 3.0  # a transient that must be left out
    res = tm.bulk_friction_torque_method(time, torque, normal_force, 2.0, R_C)
    assert res.samples == np.count_nonzero(time >= 2.0) and res.steady_start_time == pytest.approx(2.0)
    assert res.mu_star_mean == pytest.approx(mu0, abs=4 * res.mu_star_sem)
    assert res.normal_stress_mean == pytest.approx(sigma0, rel=1e-3)
    naive = res.mu_star_std / math.sqrt(res.samples)
    assert res.mu_star_sem > 3 * naive  # blocking sees the correlation
    assert res.integration_area.startswith("disc") and "blocking" in res.se_method
    # the cup's radius for the base force raises mu* by (R_e/R_c)^2
    wide = tm.bulk_friction_torque_method(time, torque, normal_force, 2.0, R_C, normal_stress_radius=R_E)
    assert wide.mu_star_mean == pytest.approx(res.mu_star_mean * (R_E / R_C) ** 2, rel=1e-3)
    assert all(isinstance(v, (int, float, str)) for v in res.attrs().values())


# ---------------------------------------------------------------- coarse-graining

A = D_P  # lattice spacing: simple cubic, touching spheres
CELL = 3.0 * D_P
MASS = 1.3e-7


@pytest.mark.parametrize("kernel,width", [("lucy", CELL), ("gaussian", CELL / 2)])
def test_weighting_function_integrates_to_one_in_3d(kernel, width):
    w = cg.KERNELS[kernel]
    cutoff = cg.KERNEL_CUTOFF[kernel] * width
    assert quad(lambda r: 4 * math.pi * r**2 * w(r, width), 0, cutoff)[0] == pytest.approx(1.0, abs=1e-10)
    h = cutoff / 40  # a 3-D Cartesian sum, off-centre
    x = np.arange(-cutoff - h, cutoff + 2 * h, h) + 0.3 * h
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    assert np.sum(w(np.sqrt(X**2 + Y**2 + Z**2), width)) * h**3 == pytest.approx(1.0, abs=2e-3)


def lattice(extent: float, z_max: float, axis=(0.0, 0.0), jitter: float = 0.0, seed: int = 0) -> np.ndarray:
    """Simple cubic lattice covering |x - x0|, |y - y0| <= extent, 0..z_max (jittered)."""
    x = np.arange(-extent, extent + A / 2, A) + 0.17 * A
    z = np.arange(0.0, z_max, A) + 0.5 * A
    pts = np.array(np.meshgrid(x + axis[0], x + axis[1], z, indexing="ij")).reshape(3, -1).T
    return pts + np.random.default_rng(seed).normal(0, jitter, pts.shape)


def bonds(points: np.ndarray, stress_of=None):
    """Nearest-neighbour bonds along x, y, z from each lattice site, with forces that make the
    contact stress ``stress_of(x_mid)`` (3x3, compression positive): f_k = a^2 sigma[k, :]."""
    ci, cj, f = [], [], []
    for k in range(3):
        e = np.zeros(3)
        e[k] = A
        mid = points + e / 2
        sigma = stress_of(mid)
        ci.append(points + e)
        cj.append(points)
        f.append(A**2 * sigma[:, k, :])
    return np.concatenate(ci), np.concatenate(cj), np.concatenate(f)


def snapshot(points, velocities, stress_of, time=0.0):
    ci, cj, f = bonds(points, stress_of)
    n = len(points)
    return cg.Snapshot(time, points, velocities, np.full(n, A / 2), np.full(n, MASS), ci, cj, f)


S_CART = np.array([[5000.0, 300.0, 200.0], [100.0, 4000.0, 150.0], [-50.0, 800.0, 6000.0]])  # Pa, not symmetric


def uniform(mid):
    return np.broadcast_to(S_CART, (len(mid), 3, 3))


@pytest.fixture(scope="module")
def grid():
    return cg.CylindricalGrid.regular((0.0, 0.0), 6 * CELL / 3 * 2, 0.0, 4 * CELL, CELL)  # 4 rings, 4 slabs


def interior(grid, margin=CELL):
    rho, z = grid.rho[grid.node_ring], grid.z[grid.node_slab]
    return (rho <= grid.rho_edges[-1] - margin) & (z >= grid.z_edges[0] + margin) & (z <= grid.z_edges[-1] - margin)


def test_uniform_field_is_recovered_inside_the_domain(grid):
    pts = lattice(grid.rho_edges[-1] + 2 * A, grid.z_edges[-1] + 2 * A, jitter=0.02 * A)
    v0 = np.array([0.01, -0.02, 0.003])
    f = cg.coarse_grain_snapshot(grid, snapshot(pts, np.tile(v0, (len(pts), 1)), uniform))
    inner = interior(grid)
    assert inner.sum() >= 10
    np.testing.assert_allclose(f.mass_density[inner], MASS / A**3, rtol=0.04)
    np.testing.assert_allclose(f.solid_fraction[inner], math.pi / 6, rtol=0.04)
    u = f.momentum_density[inner] / f.mass_density[inner, None]
    np.testing.assert_allclose(u, np.tile(v0, (inner.sum(), 1)), rtol=1e-10)
    np.testing.assert_allclose(f.kinetic_stress[inner], 0.0, atol=1e-9)  # no fluctuation
    np.testing.assert_allclose(f.contact_stress[inner].mean(0), S_CART, rtol=0.02, atol=20.0)
    np.testing.assert_allclose(f.contact_stress[inner], np.broadcast_to(S_CART, f.contact_stress[inner].shape),
                               rtol=0.05, atol=60.0)
    coordination = 2 * f.contact_density[inner] / f.number_density[inner]
    np.testing.assert_allclose(coordination, 6.0, rtol=0.03)  # simple cubic


def test_mass_momentum_and_stress_are_conserved_over_cells(grid):
    rng = np.random.default_rng(7)
    pts = lattice(grid.rho_edges[-1] + 2 * A, grid.z_edges[-1] + 2 * A, jitter=0.1 * A)
    vel = rng.normal(0, 0.01, pts.shape)
    snap = snapshot(pts, vel, lambda mid: rng.normal(0, 1000, (len(mid), 3, 3)))
    f = cg.coarse_grain_snapshot(grid, snap, branch_points=3)
    volume = grid.node_volume
    assert volume.sum() == pytest.approx(math.pi * grid.rho_edges[-1] ** 2 * grid.z_edges[-1])
    inside = grid.inside(pts)
    assert np.sum(f.mass_density * volume) == pytest.approx(MASS * inside.sum(), rel=1e-12)
    np.testing.assert_allclose((f.momentum_density * volume[:, None]).sum(0), MASS * vel[inside].sum(0), rtol=1e-10)
    # the contact stress: each contact's r (x) f, split over its branch points inside the grid
    branch = snap.contact_centre_i - snap.contact_centre_j
    s = (np.arange(3) + 0.5) / 3
    share = np.mean([grid.inside(snap.contact_centre_j + t * branch) for t in s], axis=0)
    total = np.einsum("c,ca,cb->ab", share, branch, snap.contact_force)
    np.testing.assert_allclose((f.contact_stress * volume[:, None, None]).sum(0), total, rtol=1e-10, atol=1e-15)


def test_cylindrical_transform_of_a_known_cartesian_tensor():
    theta = 0.7
    c, s = math.cos(theta), math.sin(theta)
    sym = 0.5 * (S_CART + S_CART.T)
    cyl = cg.tensor_to_cylindrical(sym, np.array(theta))
    assert cyl[0, 0] == pytest.approx(sym[0, 0] * c**2 + 2 * sym[0, 1] * s * c + sym[1, 1] * s**2)
    assert cyl[1, 1] == pytest.approx(sym[0, 0] * s**2 - 2 * sym[0, 1] * s * c + sym[1, 1] * c**2)
    assert cyl[0, 1] == pytest.approx((sym[1, 1] - sym[0, 0]) * s * c + sym[0, 1] * (c**2 - s**2))
    assert cyl[2, 1] == pytest.approx(-sym[2, 0] * s + sym[2, 1] * c)  # tau_z_theta
    assert cyl[2, 2] == pytest.approx(sym[2, 2])
    assert np.trace(cyl) == pytest.approx(np.trace(sym))
    np.testing.assert_allclose(cg.vector_to_cylindrical(np.array([c, s, 1.0]), np.array(theta)), [1, 0, 1], atol=1e-15)


def test_theta_average_of_a_uniform_cartesian_stress(grid):
    pts = lattice(grid.rho_edges[-1] + 2 * A, grid.z_edges[-1] + 2 * A)
    ds = cg.coarse_grain(grid, [snapshot(pts, np.zeros_like(pts), uniform)])
    rings = ds["contact_stress"].isel(time=0, rho=slice(1, 3), z=slice(1, 3))  # away from axis and walls
    expected = {("rho", "rho"): (S_CART[0, 0] + S_CART[1, 1]) / 2, ("theta", "theta"): (S_CART[0, 0] + S_CART[1, 1]) / 2,
                ("z", "z"): S_CART[2, 2], ("rho", "theta"): (S_CART[0, 1] - S_CART[1, 0]) / 2}
    for (row, col), value in expected.items():
        np.testing.assert_allclose(rings.sel(row=row, column=col), value, rtol=0.04, atol=60.0)
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name


def test_rigid_rotation_is_recovered_about_an_offset_axis():
    axis, omega = (0.002, -0.001), 0.31
    grid = cg.CylindricalGrid.regular(axis, 8 * CELL / 3 * 2, 0.0, 3 * CELL, CELL)
    pts = lattice(grid.rho_edges[-1] + 2 * A, grid.z_edges[-1] + 2 * A, axis=axis, jitter=0.05 * A, seed=2)
    rel = pts - np.array([axis[0], axis[1], 0.0])
    vel = omega * np.column_stack([-rel[:, 1], rel[:, 0], np.zeros(len(pts))])
    ds = cg.coarse_grain(grid, [snapshot(pts, vel, uniform)])
    u = cg.velocity_theta_field(ds).isel(z=1)
    inner = u["rho"] <= grid.rho_edges[-1] - CELL
    np.testing.assert_allclose((u / (omega * u["rho"])).where(inner, drop=True), 1.0, rtol=0.02)
    u_rho = (ds["momentum_density"].sel(component="rho") / ds["mass_density"]).isel(time=0, z=1)
    assert float(np.abs(u_rho).where(inner, drop=True).max()) < 0.01 * omega * grid.rho_edges[-1]


def shear_zone_stress(pressure: float, tau: float, axis=(0.0, 0.0)):
    """Cartesian stress of a bed sheared by a head turning at +Omega: isotropic P plus
    sigma[z, theta] = sigma[theta, z] = -tau (compression positive, resisting the head)."""
    def stress_of(mid):
        theta = np.arctan2(mid[:, 1] - axis[1], mid[:, 0] - axis[0])
        cyl = np.zeros((len(mid), 3, 3)) + pressure * np.eye(3)
        cyl[:, 2, 1] = cyl[:, 1, 2] = -tau
        q = cg._rotation(theta)
        return np.einsum("nca,ncd,ndb->nab", q, cyl, q)  # Q^T sigma Q
    return stress_of


def test_local_friction_profile_and_bulk_mu_from_synthetic_shear(grid):
    pts = lattice(grid.rho_edges[-1] + 2 * A, grid.z_edges[-1] + 2 * A, jitter=0.02 * A)
    pressure, omega = 5000.0, tm.angular_velocity_from_rpm(3.0)
    snaps = [snapshot(pts, np.zeros_like(pts), shear_zone_stress(pressure, mu * pressure), time=t)
             for t, mu in [(1.0, 0.9), (2.0, 0.44), (3.0, 0.46), (4.0, 0.45)]]  # first one in the transient
    ds = cg.coarse_grain(grid, snaps)
    band = (grid.z[1], grid.z[2])
    prof = cg.radial_profiles(ds, band, omega, R_C, cup_radius=grid.rho_edges[-1], steady_start_time=2.0)
    inner = prof["rho"] <= grid.rho_edges[-1] - CELL
    np.testing.assert_allclose(prof["local_friction"].where(inner, drop=True)[1:], 0.45, rtol=0.04)
    np.testing.assert_allclose(prof["coordination_number"].where(inner, drop=True), 6.0, rtol=0.03)
    assert prof["rho_star"].values[-1] < 1.0
    for name, var in {**prof.data_vars, **prof.coords}.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name
    res = cg.bulk_friction_local_method(ds, band, omega, R_C, rho_min=grid.rho[0], rho_max=grid.rho[2],
                                        steady_start_time=2.0)
    assert res.mu_star == pytest.approx(0.45, rel=0.04) and res.snapshots == 3
    assert res.mu_star_std == pytest.approx(0.01, rel=0.1)
    # the sense of rotation: the same bed under a head turning the other way reads the same
    mirrored = cg.coarse_grain(grid, [snapshot(pts, np.zeros_like(pts), shear_zone_stress(pressure, -0.45 * pressure))])
    assert cg.bulk_friction_local_method(mirrored, band, -omega, R_C, grid.rho[0], grid.rho[2]).mu_star == \
        pytest.approx(0.45, rel=0.04)


def test_radial_average_weightings():
    profile = xr.DataArray(np.array([9.0, 1.0, 2.0, 3.0, 4.0]), dims="rho", coords={"rho": [0.5, 1.0, 2.0, 3.0, 4.0]})
    assert cg.radial_average(profile, 0.5) == pytest.approx(2.5)  # the no-shear ring left out
    assert cg.radial_average(profile, 0.5, weighting="area") == pytest.approx(30 / 10)
    assert cg.radial_average(profile, 0.5, weighting="torque") == pytest.approx(100 / 30)
    assert cg.radial_average(profile, 0.5, 3.0) == pytest.approx(2.0)


# ---------------------------------------------------------------- flow state

OMEGA, BLADE_BOTTOM, H_GAMMA = tm.angular_velocity_from_rpm(3.0), 0.020, 10 * D_P


def velocity_field(profile, noise: float = 0.0, seed: int = 0, dz: float = 0.8e-3, z0: float = 0.4e-3) -> xr.DataArray:
    """U_theta(rho, z) = Omega rho profile(depth below the blades), the material between the
    blades (depth < 0) co-rotating, smoothed in z as a Lucy kernel of 3.2 d_p would, sampled on
    cells of height dz (+ noise in units of Omega R_c per cell)."""
    rho = np.arange(0.5, 25, 1.6) * 1e-3
    fine = np.arange(0.0, BLADE_BOTTOM + 4e-3, 0.05e-3)
    depth = BLADE_BOTTOM - fine
    shape = np.where(depth < 0, 1.0, profile(np.maximum(depth, 0.0)))
    c = 3.2 * D_P
    q = np.abs(np.arange(-c, c + 1e-9, 0.05e-3)) / c
    window = (1 + 3 * q) * (1 - q) ** 3 * (1 - q)  # ~ Lucy projected on z
    smooth = np.convolve(np.pad(shape, len(q) // 2, mode="edge"), window / window.sum(), mode="valid")
    z = np.arange(z0, BLADE_BOTTOM + 3.6e-3, dz)
    u = OMEGA * rho[:, None] * np.interp(z, fine, smooth)[None, :] * np.where(rho > 0.023, 0.8, 1.0)[:, None]  # wall drag
    u = u + np.random.default_rng(seed).normal(0, noise * OMEGA * R_C, u.shape)
    return xr.DataArray(u, dims=("rho", "z"), coords={"rho": rho, "z": z}, attrs={"units": "m s-1"})


FIELDS = {
    "rigid_rotation": lambda d: np.ones_like(d),
    "shear_band": lambda d: np.clip(1 - d / H_GAMMA, 0, None),  # linear over H_gamma (ref. 9)
    "head_slip": lambda d: np.zeros_like(d),
}


@pytest.mark.parametrize("cells", [(0.8e-3, 0.4e-3), (1.6e-3, 0.0), (1.6e-3, 0.8e-3), (1.6e-3, 1.2e-3)])
@pytest.mark.parametrize("expected", list(FIELDS))
def test_flow_state_of_synthetic_fields(expected, cells):
    criterion = fs.FlowCriterion.for_particles(D_P, rho_min=R_I)
    field = velocity_field(FIELDS[expected], dz=cells[0], z0=cells[1])  # fine cells, and 3.2 d_p ones
    state = fs.classify_flow(field, OMEGA, BLADE_BOTTOM, criterion)
    assert state.state == expected, state.reason
    assert state.ok == (expected == "shear_band")
    attrs = state.attrs()
    assert attrs["flow_state"] == expected and attrs["flow_criterion_rigid_fraction"] == 0.8
    assert all(isinstance(v, (str, float)) for v in attrs.values())


@pytest.mark.parametrize("expected", list(FIELDS))
def test_flow_state_is_robust_to_noise(expected):
    criterion = fs.FlowCriterion.for_particles(D_P, rho_min=R_I)
    for seed in range(20):  # cell noise of 10 % of the tip speed
        field = velocity_field(FIELDS[expected], noise=0.1, seed=seed)
        assert fs.classify_flow(field, OMEGA, BLADE_BOTTOM, criterion).state == expected
    # a negative Omega (head turning the other way) with the mirrored field
    mirrored = -velocity_field(FIELDS[expected])
    assert fs.classify_flow(mirrored, -OMEGA, BLADE_BOTTOM, criterion).state == expected


def test_flow_state_attrs_go_into_netcdf(tmp_path):
    criterion = fs.FlowCriterion.for_particles(D_P, rho_min=R_I)
    state = fs.classify_flow(velocity_field(FIELDS["rigid_rotation"]), OMEGA, BLADE_BOTTOM, criterion)
    path = tmp_path / "run.nc"
    xr.Dataset(attrs=state.attrs()).to_netcdf(path)
    back = xr.open_dataset(path)
    assert back.attrs["flow_state"] == "rigid_rotation" and back.attrs["flow_criterion_rho_max"] == "inf"


@pytest.mark.parametrize("expected", list(FIELDS))
def test_flow_state_from_coarse_grained_particles(expected):
    """The whole path: particles -> coarse_grain -> velocity_theta_field -> classify_flow."""
    blade_bottom, top = 14 * D_P, 18 * D_P
    grid = cg.CylindricalGrid.regular((0.0, 0.0), 12 * D_P, 0.0, top, 3.2 * D_P)
    pts = lattice(grid.rho_edges[-1] + 2 * A, top, jitter=0.05 * A)
    shape = np.where(pts[:, 2] > blade_bottom, 1.0, FIELDS[expected](np.maximum(blade_bottom - pts[:, 2], 0.0)))
    vel = OMEGA * shape[:, None] * np.column_stack([-pts[:, 1], pts[:, 0], np.zeros(len(pts))])
    none = np.zeros((0, 3))
    snap = cg.Snapshot(0.0, pts, vel, np.full(len(pts), A / 2), np.full(len(pts), MASS), none, none, none)
    u = cg.velocity_theta_field(cg.coarse_grain(grid, [snap]))
    assert u.dims == ("rho", "z") and u.attrs["units"] == "m s-1"
    criterion = fs.FlowCriterion.for_particles(D_P, rho_min=2 * D_P)
    assert fs.classify_flow(u, OMEGA, blade_bottom, criterion).state == expected


def test_cell_size_study_finds_the_cells_that_resolve_the_blade_root():
    """A shear zone that carries tau = mu P beyond the blades' root R_i and none inside it:
    rings wider than R_i mix the core into the radial mean beyond R_i and read low, finer rings
    (edges on R_i) approach mu as the kernel's smear of the step narrows; a slab taller than the
    shear zone gives no number, and says so."""
    from shearcal.ft4.cell_size import NO_CELL_IN_BAND, OK, converged_below, local_method_by_cell_size
    from shearcal.ft4.geometry import cell_geometry

    g = cell_geometry({"cup_radius_dp": 10.0, "blade_tip_radius_dp": 8.0, "blade_root_radius_dp": 2.5,
                       "blade_height_dp": 2.0, "blade_count": 18, "head_particle_diameter_dp": 1.0,
                       "head_particle_spacing_dp": 0.6, "bed_height_dp": 16.0}, D_P)
    mu, pressure, omega = 0.4, 5000.0, tm.angular_velocity_from_rpm(3.0)

    def stress_of(mid):
        rho = np.hypot(mid[:, 0], mid[:, 1])
        tau = np.where(rho > g.blade_root_radius, mu * pressure, 0.0)
        theta = np.arctan2(mid[:, 1], mid[:, 0])
        cyl = np.zeros((len(mid), 3, 3)) + pressure * np.eye(3)
        cyl[:, 2, 1] = cyl[:, 1, 2] = -tau
        q = cg._rotation(theta)
        return np.einsum("nca,ncd,ndb->nab", q, cyl, q)

    pts = lattice(g.cup_radius + 2 * A, g.head_disc_z + A, jitter=0.02 * A, seed=3)
    snaps = [snapshot(pts, np.zeros_like(pts), stress_of, time=t) for t in (0.0, 1.0)]
    top = g.head_disc_z
    z_band = (top - 11.0 * D_P, top - 8.0 * D_P)
    sizes = [12.0, 5.0, 2.5, 1.25]
    ds = local_method_by_cell_size(g, omega, z_band, 0.0, snaps, sizes)
    status = dict(zip(sizes, ds["status"].values))
    assert status[12.0].startswith(NO_CELL_IN_BAND) and np.isnan(ds["mu_star_local"].sel(cell_size_dp=12.0))
    assert all(status[s] == OK for s in sizes[1:])
    error = {s: abs(float(ds["mu_star_local"].sel(cell_size_dp=s)) - mu) for s in sizes[1:]}
    assert error[5.0] > 0.15 * mu  # the ring [0, 5 d_p] is half core
    assert error[5.0] > error[2.5] > error[1.25] and error[1.25] < 0.03 * mu
    assert int(ds["rings"].sel(cell_size_dp=1.25)) == 8 and float(ds["radial_cell_dp"].sel(cell_size_dp=2.5)) == 2.5
    one_pair = ds.expand_dims(pair=[0])
    assert converged_below(one_pair, 0.01) == 2.5 and np.isnan(converged_below(one_pair, 0.005))
