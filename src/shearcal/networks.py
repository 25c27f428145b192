"""Force-network analysis of a contact set (paper section 5.2, Figs. 8-10): geometry-agnostic.

A contact set is its branch vectors (``(n, 3)``, from one particle centre to the other) and
its contact-force magnitudes. Everything here works in whatever orthogonal frame the caller
expresses the vectors in: the HSS stage passes Cartesian (x, y, z) vectors of the Lees-Edwards
box (:func:`unwrap_hss_branch_vectors` first), the FT4 stage passes them in its local
cylindrical (rho, theta, z) frame.

* :func:`force_pdf`: PDF of the normalised contact force f = |F|/<F> on logarithmic bins (Fig. 9);
* :func:`branch_angle_pdf`: polar PDF of the branch-vector angle in one plane (Figs. 8, 10), for
  the strong (|F| > <F>) and weak (|F| <= <F>) networks with :func:`strong_weak_angle_pdfs`;
* :func:`fabric_anisotropy`: the fabric tensor F_ij = <n_i n_j>, its deviator and the
  anisotropy of the second-order expansion P(n) = (1 + a_ij n_i n_j) / (4 pi), a_ij = 15/2 F'_ij.

Every PDF is a density on its bins: sum(density * bin width) = 1.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

# Bins of the paper's figures: 30 logarithmic force bins (Fig. 9), 72 angle bins of 5 deg (Figs. 8, 10)
DEFAULT_FORCE_BINS = 30
DEFAULT_ANGLE_BINS = 72


@dataclass(frozen=True)
class Pdf:
    """A probability density on bins: ``edges`` (k + 1), ``centres`` (k), ``density`` (k).

    ``centres`` are geometric for logarithmic bins, arithmetic otherwise; ``count`` is the
    number of samples (contacts) that went in."""

    edges: np.ndarray
    centres: np.ndarray
    density: np.ndarray
    count: int

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.edges)

    def integral(self) -> float:
        return float(np.sum(self.density * self.widths))


def network_split(force_magnitudes) -> np.ndarray:
    """The strong network: contacts with |F| > <F> (the paper's |F_c|/|F_c,mean| > 1); the
    rest (<= 1) is the weak network. Returns a boolean mask (True: strong)."""
    f = np.asarray(force_magnitudes, dtype=float)
    return f > f.mean()


def force_bin_edges(spec: dict) -> np.ndarray:
    """The logarithmic |F|/<F> bin edges of the ``networks`` config section (force_range,
    force_bins): one fixed range for every run, HSS and cell alike. A range taken from the data
    would put the lowest edge on the smallest force, so that bin always holds >= 1 contact
    in a width of ~1e-6: a spike of 1/(n w) that is the edge's choice, not the network's."""
    lo, hi = (float(v) for v in spec["force_range"])
    return np.geomspace(lo, hi, int(spec["force_bins"]) + 1)


def force_pdf(force_magnitudes, bins: int | np.ndarray = DEFAULT_FORCE_BINS, f_min: float | None = None,
              f_max: float | None = None) -> Pdf:
    """PDF of f = |F| / <F> on logarithmically spaced bins (the paper's Fig. 9).

    ``bins``: a number of bins between ``f_min`` and ``f_max`` (default: the smallest and the
    largest positive f of the set), or the edges themselves (ascending, positive). <F> is the
    mean over every contact given; contacts with f outside the bins (and |F| = 0, which has no
    place on a logarithmic axis) are left out of the density, which integrates to 1 over the
    bins (``count`` says how many went in).
    """
    f = np.asarray(force_magnitudes, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("force_pdf: force magnitudes must be a non-empty 1-d array of finite values >= 0")
    mean = f.mean()
    if mean <= 0:
        raise ValueError("force_pdf: every force is zero")
    f = f / mean
    positive = f[f > 0]
    if np.ndim(bins) == 0:
        lo = float(f_min) if f_min is not None else float(positive.min())
        hi = float(f_max) if f_max is not None else float(positive.max())
        if hi <= lo:
            hi = lo * (1 + 1e-9)
        edges = np.geomspace(lo, hi, int(bins) + 1)
    else:
        edges = np.asarray(bins, dtype=float)
        if edges.ndim != 1 or edges.size < 2 or np.any(edges <= 0) or np.any(np.diff(edges) <= 0):
            raise ValueError("force_pdf: bin edges must be positive and ascending")
    counts, _ = np.histogram(positive, bins=edges)
    total = counts.sum()
    density = counts / (total * np.diff(edges)) if total else np.zeros(len(edges) - 1)
    return Pdf(edges=edges, centres=np.sqrt(edges[:-1] * edges[1:]), density=density, count=int(total))


def branch_angles(branch_vectors, plane: tuple[int, int] = (0, 2)) -> np.ndarray:
    """Angle psi in [-pi, pi] of each branch vector projected on the plane of axes ``plane`` =
    (a, b): psi = atan2(b_b, b_a) (the paper's psi_n on the xz plane: plane = (0, 2))."""
    b = np.asarray(branch_vectors, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3:
        raise ValueError("branch vectors must be an (n, 3) array")
    a_axis, b_axis = plane
    if a_axis == b_axis or not {a_axis, b_axis} <= {0, 1, 2}:
        raise ValueError(f"plane must name two different axes of 0, 1, 2, not {plane}")
    return np.arctan2(b[:, b_axis], b[:, a_axis])


def branch_angle_pdf(branch_vectors, plane: tuple[int, int] = (0, 2), weights=None,
                     bins: int = DEFAULT_ANGLE_BINS) -> Pdf:
    """Polar PDF P(psi) of the branch-vector angle in ``plane`` over [-pi, pi] (Figs. 8, 10).

    A contact has no sign (i-j and j-i are one contact): each branch vector is counted in both
    of its directions, b and -b, with half its weight each, so that P(psi) = P(psi + pi).
    ``weights``: one per contact (default 1). The density integrates to 1 over angle [1/rad];
    an isotropic set gives 1/(2 pi) in any plane.
    """
    psi = branch_angles(branch_vectors, plane)
    w = np.ones_like(psi) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != psi.shape:
        raise ValueError("branch_angle_pdf: one weight per branch vector")
    both = np.concatenate([psi, np.where(psi > 0, psi - math.pi, psi + math.pi)])
    edges = np.linspace(-math.pi, math.pi, int(bins) + 1)
    counts, _ = np.histogram(both, bins=edges, weights=np.concatenate([w, w]) * 0.5)
    total = counts.sum()
    density = counts / (total * np.diff(edges)) if total > 0 else np.zeros(int(bins))
    return Pdf(edges=edges, centres=0.5 * (edges[:-1] + edges[1:]), density=density, count=int(psi.size))


def strong_weak_angle_pdfs(branch_vectors, force_magnitudes, plane: tuple[int, int] = (0, 2),
                           bins: int = DEFAULT_ANGLE_BINS) -> dict[str, Pdf]:
    """P(psi) of every contact, of the strong network (|F| > <F>) and of the weak one."""
    b = np.asarray(branch_vectors, dtype=float)
    strong = network_split(force_magnitudes)
    return {"all": branch_angle_pdf(b, plane, bins=bins),
            "strong": branch_angle_pdf(b[strong], plane, bins=bins),
            "weak": branch_angle_pdf(b[~strong], plane, bins=bins)}


@dataclass(frozen=True)
class Fabric:
    """Fabric tensor F_ij = <n_i n_j> (trace 1) of unit branch vectors, its deviator F'_ij, and
    the second-order anisotropy a_ij = 15/2 F'_ij of P(n) = (1 + a_ij n_i n_j) / (4 pi).

    ``anisotropy`` = sqrt(2/3 a_ij a_ij): for an axisymmetric a = A diag(-1/2, -1/2, 1) it is A;
    for a simple-shear fabric a_xz = a_zx = A (principal values +-A) it is sqrt(4/3) A.
    ``major_angle`` [rad]: the direction of the largest principal value of F' in the plane of
    axes ``plane`` (default xz), measured as :func:`branch_angles` measures psi."""

    tensor: np.ndarray
    deviator: np.ndarray
    coefficients: np.ndarray
    anisotropy: float
    major_angle: float
    count: int


def fabric_anisotropy(branch_vectors, weights=None, plane: tuple[int, int] = (0, 2)) -> Fabric:
    """The fabric tensor of a contact set and its anisotropy (see :class:`Fabric`)."""
    b = np.asarray(branch_vectors, dtype=float)
    if b.ndim != 2 or b.shape[1] != 3 or b.shape[0] == 0:
        raise ValueError("fabric_anisotropy: branch vectors must be a non-empty (n, 3) array")
    length = np.linalg.norm(b, axis=1)
    if np.any(length <= 0):
        raise ValueError("fabric_anisotropy: a branch vector of zero length has no direction")
    n = b / length[:, None]
    w = np.ones(len(n)) if weights is None else np.asarray(weights, dtype=float)
    tensor = np.einsum("k,ki,kj->ij", w, n, n) / w.sum()
    deviator = tensor - np.trace(tensor) / 3.0 * np.eye(3)
    coefficients = 7.5 * deviator
    i, j = plane
    sub = np.array([[deviator[i, i], deviator[i, j]], [deviator[j, i], deviator[j, j]]])
    vals, vecs = np.linalg.eigh(sub)
    major = vecs[:, int(np.argmax(vals))]
    angle = math.atan2(major[1], major[0])
    angle = angle - math.pi if angle > math.pi / 2 else angle + math.pi if angle <= -math.pi / 2 else angle
    return Fabric(tensor=tensor, deviator=deviator, coefficients=coefficients,
                  anisotropy=float(math.sqrt(2.0 / 3.0 * np.sum(coefficients**2))), major_angle=angle, count=len(n))


# ---- homogeneous simple shear: the periodic, tilted (Lees-Edwards) box ----------------------


def box_matrix(lengths, tilts=(0.0, 0.0, 0.0)) -> np.ndarray:
    """LAMMPS's triclinic cell as columns a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz) [m];
    ``tilts`` = (xy, xz, yz) (HSS shears in xz)."""
    lx, ly, lz = lengths
    xy, xz, yz = tilts
    return np.array([[lx, xy, xz], [0.0, ly, yz], [0.0, 0.0, lz]], dtype=float)


def minimum_image(separations, lengths, tilts=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The shortest periodic image of each separation vector (n, 3) in the triclinic box.

    The fractional coordinates are wrapped to [-1/2, 1/2] and the 27 neighbouring images are
    compared, so the result is the shortest image also in a strongly tilted box."""
    d = np.atleast_2d(np.asarray(separations, dtype=float))
    h = box_matrix(lengths, tilts)
    s = np.linalg.solve(h, d.T).T
    s -= np.round(s)
    shifts = np.array(list(itertools.product((-1, 0, 1), repeat=3)), dtype=float)
    images = (s[:, None, :] + shifts[None, :, :]) @ h.T
    best = np.argmin(np.einsum("nki,nki->nk", images, images), axis=1)
    return images[np.arange(len(d)), best]


def unwrap_hss_branch_vectors(position_i, position_j, lengths, tilts, diameter: float, forces=None):
    """Branch vectors x_i - x_j of HSS contacts, unwrapped across the periodic Lees-Edwards box
    (shortest image in the tilted cell), with those longer than ``diameter`` left out, as the
    paper does (section 5.2). Returns (branch vectors, kept mask) or, with ``forces`` (one row or
    value per contact), (branch vectors, forces of the kept contacts, kept mask)."""
    d = np.asarray(position_i, dtype=float) - np.asarray(position_j, dtype=float)
    b = minimum_image(d, lengths, tilts)
    kept = np.linalg.norm(b, axis=1) <= diameter
    if forces is None:
        return b[kept], kept
    return b[kept], np.asarray(forces)[kept], kept
