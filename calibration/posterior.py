"""The posterior of the contact parameters: a Gaussian-process surrogate (scikit-learn)
of the DEM's curves, the DEM's own packing noise, and an MCMC sampler (emcee).

Why these libraries and not GrainLearning (issue 33, measured): GrainLearning 2.0.5
declares numpy < 2, so pip's resolver refuses it beside the project's numpy 2.4.6
(``ResolutionImpossible``); installed with ``--no-deps`` it imports and its own
linear-regression tutorial runs under numpy 2.4.6, but (1) it cannot be declared in
pyproject.toml (``pip check`` flags the broken requirement, ``pip install -e .``
refuses it), and (2) its iterative Bayesian filter chooses the likelihood's width
``sigma`` by optimisation to reach a target effective sample size, with a covariance
proportional to the squared observations: the noise is tuned, not the packing noise
measured here, and every iteration needs a new batch of DEM runs. So: scikit-learn's
``GaussianProcessRegressor`` as the surrogate, ``emcee`` as the sampler.

The statistical model, for one reading of the stiffness ratio (kratio fixed):

- **Features** (:func:`features`): each curve reduced to windowed means of q/sigma3
  and of eps_v over axial-strain windows (``WINDOWS``), per confining stress, all
  stresses in one vector y.
- **Noise, measured** (:class:`Surrogate`): K >= 3 DEM runs at one parameter point
  with different packing seeds. Each feature is divided by its packing standard
  deviation (smoothed over neighbouring windows of its channel), then the design is
  rotated to its principal components (PCA, SVD) and the k leading ones are kept
  (those whose design variance is above the noise). The packings' covariance in
  those k components (Ledoit-Wolf shrinkage, sklearn.covariance, of K samples) is
  the noise covariance S; the orthogonal rest carries (almost) no parameter signal.
- **Surrogate**: one GP per kept component, kernel C x RBF (one length scale per
  parameter, fitted by maximum marginal likelihood), with the nugget FIXED to the
  component's measured packing variance S_jj (each design run is one packing), so
  the GP predicts the packing mean and says how sure it is (var_GP).
- **Likelihood**: r = z_meas - mu_GP(theta); a multivariate Student t with K - 1
  degrees of freedom and scale S + diag(var_GP(theta)) (the covariance comes from
  only K packings, so its own uncertainty widens the tails).
- **Prior**: uniform in the box (log10 E*, friction, rolling resistance).
- **Sampler**: emcee's affine-invariant ensemble, walkers started from the prior
  points of highest posterior; the evidence (for the reading's posterior
  probability) by Monte Carlo over a Sobol sample of the prior.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import emcee
import numpy as np
import pandas as pd
from scipy.linalg import solve_triangular
from scipy.optimize import minimize
from scipy.special import gammaln, logsumexp
from scipy.stats import qmc
from sklearn.covariance import LedoitWolf
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel
from threadpoolctl import threadpool_limits

#: edges of the axial-strain windows of the features (fractions); cut at the curves' end
WINDOWS = (0.0, 0.005, 0.01, 0.02, 0.035, 0.05, 0.075, 0.10, 0.14, 0.20)
CHANNELS = ("stress_ratio", "volumetric")
#: shortest GP length scale (unit box): a response smoother than this, not the packing noise
LENGTH_MIN = 0.15


# ------------------------------------------------------------------ features
def windows(top: float, edges: Sequence[float] = WINDOWS) -> np.ndarray:
    """The window edges up to axial strain ``top`` (the last window ends at top)."""
    e = [x for x in edges if x < top - 1e-9]
    return np.array(e + [top], float)


def features(curve: pd.DataFrame, sigma3: float, edges: np.ndarray) -> np.ndarray:
    """Windowed means of q/sigma3, then of eps_v (the curve linearly interpolated)."""
    x = curve["axial_strain"].to_numpy(float)
    o = np.argsort(x)
    x = x[o]
    ratio = curve["deviator_kPa"].to_numpy(float)[o] / float(sigma3)
    ev = curve["volumetric_strain"].to_numpy(float)[o]
    if x[0] > edges[0] + 1e-9 or x[-1] < edges[-1] - 1e-9:
        raise ValueError(f"curve covers axial strain {x[0]:.4f}..{x[-1]:.4f}, the windows "
                         f"{edges[0]:.4f}..{edges[-1]:.4f}")
    out = []
    for y in (ratio, ev):
        for a, b in zip(edges[:-1], edges[1:]):
            g = np.linspace(a, b, 21)
            out.append(float(np.mean(np.interp(g, x, y))))
    return np.array(out)


def feature_vector(curves: Mapping[float, pd.DataFrame], edges: np.ndarray) -> np.ndarray:
    """All confining stresses' features in one vector (stresses in sorted order)."""
    return np.concatenate([features(curves[s3], s3, edges) for s3 in sorted(curves)])


def feature_names(sigma3s: Sequence[float], edges: np.ndarray) -> list[str]:
    out = []
    for s3 in sorted(sigma3s):
        for ch in CHANNELS:
            out += [f"{s3:g}kPa/{ch}/{a:.4f}-{b:.4f}" for a, b in zip(edges[:-1], edges[1:])]
    return out


# ------------------------------------------------------------------ surrogate
def _smoothed_sd(noise: np.ndarray, block: int) -> np.ndarray:
    """Per-feature packing sd: the variance averaged over 3 neighbouring windows of the
    same channel and stress (K packings give a noisy variance), floored at 5 % of
    the block's mean variance (and never 0)."""
    var = np.var(noise, axis=0, ddof=1)
    out = np.empty_like(var)
    for i in range(0, len(var), block):
        v = var[i:i + block]
        v = np.convolve(np.pad(v, 1, mode="edge"), np.ones(3) / 3.0, mode="valid")
        m = float(np.mean(v))
        out[i:i + block] = np.maximum(v, max(0.05 * m, 1e-14))
    return np.sqrt(out)


class Surrogate:
    """GP surrogate of the whitened, PCA-reduced features, with the measured packing noise.

    ``x``: design points in the unit box (n, d); ``y``: their features (n, m), each run
    one packing; ``noise_y``: features of K >= 3 packings at one parameter point
    (may be rows of ``y`` too); ``block``: features per channel per stress (windows).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, noise_y: np.ndarray, block: int,
                 max_components: int = 6, signal_ratio: float = 1.5, seed: int = 0):
        x, y, noise_y = (np.asarray(a, float) for a in (x, y, noise_y))
        if len(noise_y) < 3:
            raise ValueError(f"the packing noise needs at least 3 packings (got {len(noise_y)})")
        self.k_packings = len(noise_y)
        self.d = x.shape[1]
        self.sd = _smoothed_sd(noise_y, block)
        self.mean = y.mean(axis=0)
        z = (y - self.mean) / self.sd
        _, s, vt = np.linalg.svd(z, full_matrices=False)
        design_var = s ** 2 / max(len(z) - 1, 1)
        k = int(np.sum(design_var > signal_ratio))
        self.k = int(min(max(k, 1), max_components, len(z) - 1 if len(z) > 1 else 1))
        self.v = vt[: self.k].T                                   # (m, k)
        self.design_var = design_var[: self.k]
        zn = ((noise_y - noise_y.mean(axis=0)) / self.sd) @ self.v
        k_ = self.k_packings
        self.noise_cov = LedoitWolf(assume_centered=True).fit(zn).covariance_ * k_ / (k_ - 1)
        self.noise_cov += 1e-9 * np.eye(self.k)
        t = z @ self.v                                            # (n, k) design scores
        self.gps = []
        with warnings.catch_warnings(), threadpool_limits(limits=1):
            warnings.simplefilter("ignore", ConvergenceWarning)
            for j in range(self.k):
                amp = max(float(np.var(t[:, j])), 1e-6)
                kern = ConstantKernel(amp, (1e-4 * amp + 1e-8, 1e3 * amp + 1e-6)) * \
                    RBF(length_scale=np.full(self.d, 0.5), length_scale_bounds=(LENGTH_MIN, 30.0))
                gp = GaussianProcessRegressor(kern, alpha=float(self.noise_cov[j, j]), normalize_y=False,
                                              n_restarts_optimizer=4, random_state=seed + j)
                gp.fit(x, t[:, j] - t[:, j].mean())
                gp.offset_ = float(t[:, j].mean())
                self.gps.append(gp)

    def project(self, y: np.ndarray) -> np.ndarray:
        """Features -> the k whitened principal scores."""
        return ((np.asarray(y, float) - self.mean) / self.sd) @ self.v

    def reconstruct(self, t: np.ndarray) -> np.ndarray:
        """Scores -> features (the discarded components at the design mean)."""
        return self.mean + self.sd * (np.asarray(t, float) @ self.v.T)

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean and variance (of the packing mean) of the k scores at unit points x (p, d).

        The fitted sklearn GPs' own prediction (kernel_, L_, alpha_), written out so
        that one call does every component without sklearn's per-call checks: the
        sampler calls it ~10^5 times (tests: equal to ``GaussianProcessRegressor.predict``)."""
        x = np.atleast_2d(np.asarray(x, float))
        mu, var = np.empty((len(x), self.k)), np.empty((len(x), self.k))
        for j, gp in enumerate(self.gps):
            ks = gp.kernel_(x, gp.X_train_)
            mu[:, j] = ks @ gp.alpha_ + gp.offset_
            v = solve_triangular(gp.L_, ks.T, lower=True, check_finite=False)
            var[:, j] = np.maximum(gp.kernel_.diag(x) - np.einsum("ij,ij->j", v, v), 0.0)
        return mu, var

    def kernels(self) -> list[str]:
        return [str(gp.kernel_) for gp in self.gps]


# ------------------------------------------------------------------ posterior
def log_student_t(r: np.ndarray, cov: np.ndarray, nu: float) -> np.ndarray:
    """Log density of a multivariate Student t (location 0, scale cov, nu dof) at rows r (p, k);
    ``cov`` (p, k, k)."""
    k = r.shape[-1]
    chol = np.linalg.cholesky(cov)
    sol = np.linalg.solve(chol, r[..., None])[..., 0]
    maha = np.sum(sol ** 2, axis=-1)
    logdet = 2.0 * np.sum(np.log(np.diagonal(chol, axis1=-2, axis2=-1)), axis=-1)
    return (gammaln((nu + k) / 2) - gammaln(nu / 2) - 0.5 * k * math.log(nu * math.pi) - 0.5 * logdet
            - 0.5 * (nu + k) * np.log1p(maha / nu))


@dataclass
class Posterior:
    """Samples (physical units) and their summaries for one reading."""
    names: list
    lo: np.ndarray
    hi: np.ndarray
    samples: np.ndarray          # (N, d) physical units
    logp: np.ndarray             # (N,)
    mode: np.ndarray             # (d,) most probable point, physical units
    log_evidence: float
    log_evidence_se: float
    acceptance: float
    autocorr_steps: list
    surrogate: Surrogate
    z_obs: np.ndarray

    def summary(self, level: float = 0.90) -> dict:
        a = 100 * (1 - level) / 2
        lo, hi = np.percentile(self.samples, [a, 100 - a], axis=0)
        med = np.median(self.samples, axis=0)
        corr = np.corrcoef(self.samples.T) if self.samples.shape[1] > 1 else np.ones((1, 1))
        return {
            "names": list(self.names),
            "most_probable": {n: float(v) for n, v in zip(self.names, self.mode)},
            "median": {n: float(v) for n, v in zip(self.names, med)},
            f"credible_{int(round(100 * level))}": {n: [float(l), float(h)] for n, l, h in zip(self.names, lo, hi)},
            f"width_{int(round(100 * level))}": {n: float(h - l) for n, l, h in zip(self.names, lo, hi)},
            "correlation": {"names": list(self.names), "matrix": np.round(corr, 4).tolist()},
            "bounds": {n: [float(l), float(h)] for n, l, h in zip(self.names, self.lo, self.hi)},
            "log_evidence": float(self.log_evidence),
            "log_evidence_se": float(self.log_evidence_se),
            "samples": int(len(self.samples)),
            "acceptance_fraction": float(self.acceptance),
            "autocorr_steps": [float(v) for v in self.autocorr_steps],
            "components": int(self.surrogate.k),
            "noise_packings": int(self.surrogate.k_packings),
            "kernels": self.surrogate.kernels(),
        }


def sample(surrogate: Surrogate, y_obs: np.ndarray, names: Sequence[str], lo: Sequence[float],
           hi: Sequence[float], walkers: int = 32, steps: int = 2500, burn: int = 800, thin: int = 5,
           n_prior: int = 4096, seed: int = 0) -> Posterior:
    """emcee over the box; the evidence by a Sobol sample of the uniform prior."""
    with threadpool_limits(limits=1):   # tiny linear algebra: BLAS threads only spin (and wait on a busy machine)
        return _sample(surrogate, y_obs, names, lo, hi, walkers, steps, burn, thin, n_prior, seed)


def _sample(surrogate, y_obs, names, lo, hi, walkers, steps, burn, thin, n_prior, seed) -> Posterior:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = len(lo)
    z_obs = surrogate.project(y_obs)
    nu = float(surrogate.k_packings - 1)
    s = surrogate.noise_cov

    def logl_unit(u: np.ndarray) -> np.ndarray:
        u = np.atleast_2d(u)
        mu, var = surrogate.predict(u)
        cov = s[None, :, :] + var[:, :, None] * np.eye(surrogate.k)[None, :, :]
        return log_student_t(z_obs[None, :] - mu, cov, nu)

    def logp(u: np.ndarray) -> np.ndarray:
        u = np.atleast_2d(u)
        out = np.full(len(u), -np.inf)
        inside = np.all((u >= 0) & (u <= 1), axis=1)
        if inside.any():
            out[inside] = logl_unit(u[inside])
        return out

    m = int(math.log2(n_prior))
    prior = qmc.Sobol(d, seed=seed).random_base2(m)
    lp = logl_unit(prior)
    log_z = float(logsumexp(lp) - math.log(len(lp)))
    w = np.exp(lp - lp.max())
    w /= w.sum()
    log_z_se = float(math.sqrt(max(np.sum(w ** 2) * len(w) - 1.0, 0.0) / len(w)))  # relative SE of Z ~ SE of log Z
    rng = np.random.default_rng(seed)
    # start the walkers from the prior points, resampled by their posterior weight, jittered
    idx = rng.choice(len(prior), size=walkers, p=w)
    p0 = np.clip(prior[idx] + rng.normal(0, 0.01, (walkers, d)), 1e-4, 1 - 1e-4)
    sampler = emcee.EnsembleSampler(walkers, d, logp, vectorize=True,
                                    moves=[(emcee.moves.DEMove(), 0.8), (emcee.moves.DESnookerMove(), 0.2)])
    sampler.random_state = np.random.RandomState(seed).get_state()   # reproducible chains
    sampler.run_mcmc(p0, steps, progress=False)
    chain = sampler.get_chain(discard=burn, thin=thin, flat=True)
    chain_lp = sampler.get_log_prob(discard=burn, thin=thin, flat=True)
    try:
        tau = list(sampler.get_autocorr_time(discard=burn, quiet=True))
    except Exception:  # noqa: BLE001 (emcee raises when the chain is too short; the value is a report)
        tau = [float("nan")] * d
    best = chain[int(np.argmax(chain_lp))]
    res = minimize(lambda u: -float(logp(u)[0]), best, method="L-BFGS-B", bounds=[(0, 1)] * d)
    mode_u = res.x if res.success and -res.fun >= chain_lp.max() else best
    return Posterior(list(names), lo, hi, lo + chain * (hi - lo), chain_lp, lo + mode_u * (hi - lo), log_z,
                     log_z_se, float(np.mean(sampler.acceptance_fraction)), tau, surrogate, z_obs)


def predictive(post: Posterior, noise_dev: np.ndarray, draws: int = 300, seed: int = 1) -> np.ndarray:
    """Posterior-predictive features (draws, m): a posterior sample, the GP's uncertainty of
    the packing mean at it, and one measured packing's deviation (resampled from the K
    noise packings, scaled by sqrt(K/(K-1)))."""
    rng = np.random.default_rng(seed)
    sur = post.surrogate
    pick = post.samples[rng.integers(len(post.samples), size=draws)]
    u = (pick - post.lo) / (post.hi - post.lo)
    mu, var = sur.predict(u)
    t = mu + rng.normal(size=mu.shape) * np.sqrt(var)
    y = sur.reconstruct(t)
    dev = noise_dev - noise_dev.mean(axis=0)
    k = len(dev)
    y = y + dev[rng.integers(k, size=draws)] * math.sqrt(k / (k - 1))
    return y


def fit_posterior(model: Callable[[np.ndarray, int], np.ndarray], names: Sequence[str], lo, hi,
                  design: np.ndarray, design_seeds: Sequence[int], noise_point: np.ndarray,
                  noise_seeds: Sequence[int], y_obs: np.ndarray, block: int, **kw) -> Posterior:
    """The whole chain on any model ``model(theta_physical, seed) -> features`` (tests)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    ys = np.array([model(th, s) for th, s in zip(design, design_seeds)])
    noise = np.array([model(noise_point, s) for s in noise_seeds])
    x = np.vstack([(design - lo) / (hi - lo), np.repeat(((noise_point - lo) / (hi - lo))[None], len(noise), 0)])
    sur = Surrogate(x, np.vstack([ys, noise]), noise, block)
    return sample(sur, y_obs, names, lo, hi, **kw)
