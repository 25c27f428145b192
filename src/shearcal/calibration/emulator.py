"""Gaussian-process emulator of mu*(mu, mu_r) from HSS runs, each run's standard error its own
noise (scikit-learn's GaussianProcessRegressor, ``alpha`` = SE^2 per run).

Inputs are scaled to the unit box of the swept ranges. The kernel is a smooth part (RBF, one
length per input, no shorter than 0.15 of a range: mu* has no finer features, and shorter
lengths would fit noise) plus a linear part (mu* rises nearly linearly in mu_r and, above
mu ~ 0.2, slowly in mu), so that a few runs already carry the trend, plus a white-noise part:
scatter beyond the runs' own SEs, which the fit then reports (``excess_noise_sd``) instead of
hiding it in wiggles. The data are centred on their mean. Means, SDs and draws are of the
emulated mean mu*, without that white noise.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, DotProduct, WhiteKernel


@dataclass
class Emulator:
    gp: GaussianProcessRegressor
    lower: np.ndarray  # (2,) the box's lower corner (mu, mu_r)
    span: np.ndarray  # (2,) its size
    offset: float  # the data's mean, removed before the fit

    def _scale(self, x) -> np.ndarray:
        return (np.atleast_2d(np.asarray(x, dtype=float)) - self.lower) / self.span

    @property
    def white(self) -> float:
        """The fitted scatter beyond the runs' SEs (variance, unit of mu*^2)."""
        return float(self.gp.kernel_.k2.noise_level)

    @property
    def excess_noise_sd(self) -> float:
        return float(np.sqrt(self.white))

    def predict(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Mean and standard deviation of the emulated mean mu* at ``x`` (n, 2) = (mu, mu_r)."""
        mean, sd = self.gp.predict(self._scale(x), return_std=True)
        return mean + self.offset, np.sqrt(np.clip(sd**2 - self.white, 0.0, None))

    def sample(self, x, n: int, seed: int = 0) -> np.ndarray:
        """``n`` joint draws of the emulated mean mu* at the points ``x``: (len(x), n)."""
        mean, cov = self.gp.predict(self._scale(x), return_cov=True)
        cov = cov - self.white * np.eye(len(cov))
        w, v = np.linalg.eigh(0.5 * (cov + cov.T))
        root = v * np.sqrt(np.clip(w, 0.0, None))
        z = np.random.default_rng(seed).standard_normal((len(cov), n))
        return (mean + self.offset)[:, None] + root @ z

    def variance_after(self, x_new, noise: np.ndarray, targets) -> np.ndarray:
        """The emulator's variance at ``targets`` once runs at ``x_new`` (noise variances
        ``noise``) are added, with the hyperparameters kept (it does not depend on their mu*)."""
        k = self.gp.kernel_
        X = np.vstack([self.gp.X_train_, self._scale(x_new)])
        alpha = np.concatenate([np.broadcast_to(self.gp.alpha, len(self.gp.X_train_)), noise])
        K = k(X) + np.diag(alpha)
        T = self._scale(targets)
        Kt = k(T, X)
        prior = k.diag(T) - self.white
        return np.clip(prior - np.einsum("ij,ji->i", Kt, np.linalg.solve(K, Kt.T)), 0.0, None)

    @property
    def kernel(self) -> str:
        return str(self.gp.kernel_)


def fit_emulator(x, y, se, lower, upper, seed: int = 0, optimize: bool = True) -> Emulator:
    """Fit to runs at ``x`` (n, 2) with mu* ``y`` and standard errors ``se``."""
    x, y, se = np.asarray(x, float), np.asarray(y, float), np.asarray(se, float)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    span = np.where(upper > lower, upper - lower, 1.0)
    offset = float(np.mean(y))
    kernel = ((ConstantKernel(1e-3, (1e-6, 1.0)) * RBF([0.5, 0.5], (0.15, 20.0))
               + ConstantKernel(1e-3, (1e-6, 1.0)) * DotProduct(sigma_0=1.0, sigma_0_bounds="fixed"))
              + WhiteKernel(1e-8, (1e-10, 1e-2)))
    gp = GaussianProcessRegressor(kernel=kernel, alpha=np.maximum(se, 1e-4) ** 2, normalize_y=False,
                                  n_restarts_optimizer=4 if optimize else 0, random_state=seed,
                                  optimizer="fmin_l_bfgs_b" if optimize else None)
    with warnings.catch_warnings():
        # a length at its bound (e.g. a flat direction) is an answer, reported in the kernel
        warnings.simplefilter("ignore", ConvergenceWarning)
        gp.fit((x - lower) / span, y - offset)
    return Emulator(gp, lower, span, offset)


def leave_one_out(em: Emulator, x, y, se) -> dict:
    """Each run predicted from the others (hyperparameters of the full fit): its error against
    the combined uncertainty sqrt(SE^2 + sd_LOO^2). An emulator that is honest about itself
    has |z| mostly below 2 and an RMS z near 1."""
    x, y, se = np.asarray(x, float), np.asarray(y, float), np.asarray(se, float)
    errors, sds = np.full(len(y), np.nan), np.full(len(y), np.nan)
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        gp = GaussianProcessRegressor(kernel=em.gp.kernel_, alpha=np.maximum(se[keep], 1e-4) ** 2, optimizer=None)
        gp.fit(em._scale(x[keep]), y[keep] - em.offset)
        m, s = gp.predict(em._scale(x[i]), return_std=True)
        errors[i], sds[i] = y[i] - (m[0] + em.offset), s[0]
    z = errors / np.sqrt(se**2 + sds**2)
    return {"error": errors, "sd": sds, "z": z, "rms_z": float(np.sqrt(np.mean(z**2))) if len(z) else float("nan"),
            "max_abs_error": float(np.max(np.abs(errors))) if len(z) else float("nan")}
