"""shearcal.networks against synthetic contact sets whose answers are known analytically."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearcal import networks as nw


def isotropic_directions(n: int, rng) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


def sample_second_order(a: np.ndarray, n: int, rng) -> np.ndarray:
    """Unit vectors from P(n) = (1 + a_ij n_i n_j) / (4 pi) (a traceless) by rejection."""
    bound = 1.0 + np.linalg.eigvalsh(a).max()
    out = []
    while sum(len(o) for o in out) < n:
        v = isotropic_directions(4 * n, rng)
        p = 1.0 + np.einsum("ki,ij,kj->k", v, a, v)
        out.append(v[rng.uniform(0, bound, len(v)) < p])
    return np.concatenate(out)[:n]


# ---- PDFs integrate to 1 ---------------------------------------------------------------------


def test_force_pdf_integrates_to_one_on_log_bins():
    rng = np.random.default_rng(1)
    forces = rng.exponential(2.0e-3, 20000)  # N: the classic exponential tail
    pdf = nw.force_pdf(forces, bins=25)
    assert pdf.integral() == pytest.approx(1.0, abs=1e-12)
    ratios = pdf.edges[1:] / pdf.edges[:-1]
    assert np.allclose(ratios, ratios[0])  # logarithmic bins
    assert np.allclose(pdf.centres, np.sqrt(pdf.edges[1:] * pdf.edges[:-1]))
    # normalised by the mean: an exponential of mean 1 has density exp(-f)
    mid = (pdf.centres > 0.3) & (pdf.centres < 3.0)
    assert np.allclose(pdf.density[mid], np.exp(-pdf.centres[mid]), rtol=0.1)


def test_force_pdf_given_edges_leaves_out_zero_and_out_of_range():
    # <F> = 4: f = 0, 0.25, 0.25, 0.5, 4 -- the zero (no place on a log axis) and f = 4 (past
    # the last edge) are left out of the density, not out of the mean
    pdf = nw.force_pdf(np.array([0.0, 1.0, 1.0, 2.0, 16.0]), bins=np.geomspace(0.2, 3.0, 5))
    assert pdf.count == 3
    assert pdf.integral() == pytest.approx(1.0)


def test_config_force_bins_have_no_spike_at_the_smallest_force():
    """An exponential P(f) = exp(-f) tends to 1 as f -> 0. On bins whose lowest edge is the
    smallest sample, that bin holds >= 1 contact by construction, in a width of ~1/n: its density
    reads ~1/(n w) >> 1 (the spike the cell's Fig. 9 showed). On the config's fixed range every
    low bin reads exp(-f) within its counting noise, and the cell's shear zone uses those bins."""
    from types import SimpleNamespace

    from shearcal.core.config import load_config
    from shearcal.ft4.analysis import network_dataset

    spec = load_config()["networks"]
    rng = np.random.default_rng(3)
    f = rng.exponential(1.0, 20000)
    lowest = nw.force_pdf(f, bins=30)
    assert lowest.density[0] > 3 * np.exp(-lowest.centres[0])  # the spike a data-set lower edge makes
    pdf = nw.force_pdf(f, bins=nw.force_bin_edges(spec))
    assert pdf.edges[0] == spec["force_range"][0] and len(pdf.density) == spec["force_bins"]
    low = pdf.centres < 0.1
    expected = np.exp(-pdf.centres[low]) * pdf.count * pdf.widths[low]  # contacts per bin
    # 5 sigma of Poisson noise per bin (+1 for the emptiest)
    assert np.all(np.abs(pdf.density[low] * pdf.count * pdf.widths[low] - expected) < 5 * np.sqrt(expected) + 1)
    # the cell: every contact inside its shear zone, the same bins
    centres = np.column_stack([rng.uniform(-1, 1, (f.size, 2)), rng.uniform(0, 1, f.size)])
    snap = SimpleNamespace(contact_centre_i=centres, contact_centre_j=centres + rng.normal(0, 0.01, (f.size, 3)),
                           contact_force=f[:, None] * np.array([[0.0, 0.0, 1.0]]))
    ds, attrs = network_dataset([snap], (-1.0, 2.0), (0.0, 2.0), spec)
    assert np.allclose(ds["force_bin"].values, pdf.centres) and np.allclose(ds["force_pdf"].values, pdf.density, atol=1e-9)
    assert attrs["force_pdf_fraction_in_range"] == pytest.approx(pdf.count / f.size)
    assert ds.sizes["angle_bin"] == spec["angle_bins"]


def test_angle_pdf_integrates_to_one_and_is_centrosymmetric():
    rng = np.random.default_rng(2)
    b = sample_second_order(np.array([[0, 0, 0.5], [0, 0, 0], [0.5, 0, 0]]), 5000, rng)
    pdf = nw.branch_angle_pdf(b, plane=(0, 2), bins=36)
    assert pdf.integral() == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(pdf.density, np.roll(pdf.density, 18))  # P(psi) = P(psi + pi)
    for name, p in nw.strong_weak_angle_pdfs(b, rng.exponential(1.0, len(b)), bins=36).items():
        assert p.integral() == pytest.approx(1.0, abs=1e-12), name


# ---- isotropic set: flat PDF, no anisotropy ------------------------------------------------


@pytest.mark.parametrize("plane", [(0, 2), (0, 1), (1, 2)])
def test_isotropic_set_gives_flat_angle_pdf(plane):
    """Sampling error: each of k = 36 bins holds a binomial count of n = 200000 contacts with
    p = 1/k, so its density has a relative SD sqrt((1 - p)/(n p)) = 1.3%; every bin must be
    within 5 SD of 1/(2 pi) (a false failure has probability ~ 36 x 6e-7)."""
    rng = np.random.default_rng(3)
    n, k = 200_000, 36
    pdf = nw.branch_angle_pdf(isotropic_directions(n, rng) * 5e-4, plane=plane, bins=k)
    rel_sd = math.sqrt((1 - 1 / k) / (n / k))
    assert np.max(np.abs(pdf.density * 2 * math.pi - 1.0)) < 5 * rel_sd


def test_isotropic_set_has_no_fabric_anisotropy():
    """F'_ij of n random unit vectors has an SD of about sqrt(2/15/n) per component: with n =
    200000 the scalar anisotropy (7.5 x that, a few components) is ~0.005; 0.02 is 4x that."""
    rng = np.random.default_rng(4)
    fab = nw.fabric_anisotropy(isotropic_directions(200_000, rng))
    assert np.trace(fab.tensor) == pytest.approx(1.0)
    assert np.allclose(fab.tensor, np.eye(3) / 3, atol=0.003)
    assert fab.anisotropy < 0.02


# ---- anisotropic sets: their known anisotropy ---------------------------------------------


def test_axisymmetric_set_gives_its_anisotropy():
    rng = np.random.default_rng(5)
    A = 0.6
    a = A * np.diag([-0.5, -0.5, 1.0])
    fab = nw.fabric_anisotropy(sample_second_order(a, 200_000, rng))
    assert np.allclose(fab.coefficients, a, atol=0.03)
    assert fab.anisotropy == pytest.approx(A, abs=0.02)


def test_shear_fabric_gives_its_anisotropy_direction_and_polar_pdf():
    """a_xz = a_zx = A: principal directions at +-45 deg in xz, and the projected PDF
    P(psi) = (1 + 2/3 A sin 2 psi) / (2 pi) (P(n) integrated over the direction out of the plane)."""
    rng = np.random.default_rng(6)
    A = 0.5
    a = np.array([[0.0, 0.0, A], [0.0, 0.0, 0.0], [A, 0.0, 0.0]])
    b = sample_second_order(a, 300_000, rng)
    fab = nw.fabric_anisotropy(b)
    assert fab.coefficients[0, 2] == pytest.approx(A, abs=0.02)
    assert fab.anisotropy == pytest.approx(math.sqrt(4 / 3) * A, abs=0.02)
    assert fab.major_angle == pytest.approx(math.pi / 4, abs=0.03)
    pdf = nw.branch_angle_pdf(b, plane=(0, 2), bins=36)
    expected = (1 + 2 / 3 * A * np.sin(2 * pdf.centres)) / (2 * math.pi)
    # bin averages of sin 2psi over 10 deg bins are 0.995 x the centre value; sampling ~1%
    assert np.allclose(pdf.density, expected, rtol=0.05)


def test_strong_network_is_the_part_above_the_mean_force():
    f = np.array([1.0, 1.0, 1.0, 5.0])  # mean 2
    assert nw.network_split(f).tolist() == [False, False, False, True]
    # strong contacts along z, weak along x: the two PDFs peak where their contacts point
    b = np.array([[1e-4, 0, 0]] * 3 + [[0, 0, 1e-4]])
    pdfs = nw.strong_weak_angle_pdfs(b, f, bins=4)
    # bins [-pi, -pi/2), [-pi/2, 0), [0, pi/2), [pi/2, pi]: z (psi = pi/2) and -z fall on bin edges
    assert pdfs["weak"].density[[0, 2]].sum() > 0 and pdfs["strong"].count == 1


# ---- HSS: branch vectors across the tilted periodic box ------------------------------------


def test_unwrap_across_tilted_periodic_boundary():
    d_p = 1.0
    lengths, tilts = (10.0, 10.0, 10.0), (0.0, 3.0, 0.0)  # xz tilt: the top image is shifted by 3 in x
    true = np.array([[0.3, 0.2, 0.9], [-0.95, 0.0, 0.1], [0.0, 0.6, -0.7]])
    xj = np.array([[5.0, 5.0, 9.6], [0.4, 5.0, 5.0], [2.0, 9.8, 0.3]])
    xi = xj + true
    # wrap i into the box as LAMMPS holds it: across z (and its tilt), x, and y
    h = nw.box_matrix(lengths, tilts)
    s = np.linalg.solve(h, xi.T).T
    xi_wrapped = (s - np.floor(s)) @ h.T
    assert not np.allclose(xi_wrapped, xi)
    b, forces, kept = nw.unwrap_hss_branch_vectors(xi_wrapped, xj, lengths, tilts, d_p, forces=np.arange(3.0))
    assert kept.all()
    assert np.allclose(b, true)
    assert forces.tolist() == [0.0, 1.0, 2.0]
    # the naive difference across the top boundary is a box length long and not a contact
    assert np.linalg.norm(xi_wrapped[0] - xj[0]) > 5


def test_unwrap_drops_vectors_longer_than_the_diameter_and_keeps_short_ones():
    lengths, tilts = (10.0, 10.0, 10.0), (0.0, -4.0, 0.0)
    xj = np.zeros((3, 3)) + 0.1
    true = np.array([[0.5, 0.0, 0.0], [1.2, 0.0, 0.0], [0.0, 0.0, -0.99]])
    b, kept = nw.unwrap_hss_branch_vectors(xj + true, xj, lengths, tilts, 1.0)
    assert kept.tolist() == [True, False, True]
    assert np.allclose(b, true[[0, 2]])
    # the minimum image of an already short vector is itself (pair/local's dx, dy, dz)
    assert np.allclose(nw.minimum_image(true, lengths, tilts), true)


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError):
        nw.force_pdf(np.array([1.0, -1.0]))
    with pytest.raises(ValueError):
        nw.branch_angle_pdf(np.zeros((3, 2)))
    with pytest.raises(ValueError):
        nw.branch_angles(np.ones((3, 3)), plane=(1, 1))
