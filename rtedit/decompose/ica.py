"""``MotionICA``: the paper's decomposition ``x = E{x} + P A u`` as an estimator.

Follows scikit-learn's estimator conventions: the constructor only stores
arguments, ``fit`` does the work, fitted attributes end in ``_``.
Components come out ordered by the variance each reconstructs (largest
first) with a fixed sign (each mixing column's largest entry positive), so
the same seed gives the same numbers and component 3 stays component 3.

Two kinds of independence (``independence``):

- ``temporal`` (the paper's, and the default): the sources ``u(t)`` are
  independent over the frames, which are the samples; FastICA rotates the
  whitened principal scores.
- ``spatial``: the components' maps (the columns of ``P A``) are
  independent over the dims, which are the samples, and the sources are
  their time courses, free to be correlated. For particles (300,000 dims
  and 120 frames) this is the better-posed problem: temporal ICA estimates a
  k x k rotation from 120 strongly autocorrelated samples of smooth,
  monotone signals (a rise, a widening, a drift) and mixes them, where
  spatial ICA has 300,000 samples and finds the groups of particles that
  move together (the cap, the stem, the dust, what the wind carries). On
  the built-in explosion at k = 5 the best component for the plume's
  height correlates 0.99 with it spatially and 0.65 temporally. The same
  k principal components are kept either way, so the reconstruction
  ``E{x} + P A u`` is the same; only the rotation within them differs.
"""

from __future__ import annotations

import warnings

import numpy as np

from rtedit.decompose.fastica import fastica, negentropy, principal_variances, whiten
from rtedit.decompose.features import features
from rtedit.errors import RteditError


INDEPENDENCE = ("temporal", "spatial")

SPATIAL_STARTS = 4
"""Random starts of spatial ICA; the one with the largest negentropy is kept."""

SPATIAL_SAMPLE = 20_000
"""Dims (drawn with the seed) spatial ICA estimates its k x k rotation on, so that its cost does not grow
with the dims (the maps of all dims are then the loadings times the rotation)."""

SPATIAL_CONTRAST = "exp"
"""FastICA's contrast for spatial ICA. A particle motion's maps are strongly super-Gaussian (most particles
barely take part in a pattern, a few move far), for which ``-exp(-y^2/2)`` is Hyvarinen's choice: on the
built-in explosion at k = 5 the component that carries the wind then holds 89-99 % of the centroid's drift
(by start and size), where logcosh leaves 84-94 % in it and the rest in the rise."""


class ConvergenceWarning(UserWarning):
    """FastICA needed a retry, or did not converge even then."""


class NotFittedError(RteditError, AttributeError):
    """A fitted attribute or method was used before ``fit``."""


def components_for_variance(variances: np.ndarray, share: float) -> int:
    """The smallest number of principal components holding ``share`` of the variance."""
    total = variances.sum()
    if total <= 0:
        return 1
    return int(np.searchsorted(np.cumsum(variances) / total, share - 1e-12) + 1)


class MotionICA:
    """Independent components of motion data.

    Parameters
    ----------
    n_components : int, optional
        Number of components ``k``; by default the smallest number of
        principal components that hold ``variance`` of the variance.
    variance : float, default 0.95
    representation : {"points", "quaternions", "euler", "expmap"}, default "points"
        Used when ``fit`` is given a skeletal Motion.
    random_state : int, default 0
        Seeds FastICA's initial rotation.
    max_iter : int, default 200
    tol : float, default 1e-4
    independence : {"temporal", "spatial"}, default "temporal"
        What is independent: the sources over the frames (the paper's), or
        the mixing columns over the dims (for very wide data: particles).

    Attributes
    ----------
    mean_ : ndarray of shape (n_dims,)
        ``E{x}``.
    mixing_ : ndarray of shape (n_dims, k)
        The paper's ``P A``: ``X ~ sources_ @ mixing_.T + mean_``.
    sources_ : ndarray of shape (n_frames, k)
        ``u(t)``, zero mean and unit variance (uncorrelated when temporal).
    explained_variance_ : ndarray of shape (k,)
        Share of the data's variance each component reconstructs: its
        motion's variance (temporal), or, as the sources of spatial ICA are
        correlated, the variance it accounts for (the data's projection on
        its motion, ``sum_t <x(t) - E{x}, m_i u_i(t)>``), so that the shares
        sum to the share the k principal components hold either way.
    n_iter_ : int
    converged_ : bool
    retries_ : list of str
        What was done when FastICA did not converge at first.
    data_ : FeatureData
        The fitted data (matrix, frame ranges, how to decode).
    """

    def __init__(self, n_components: int | None = None, *, variance: float = 0.95,
                 representation: str = "points", random_state: int = 0, max_iter: int = 200,
                 tol: float = 1e-4, independence: str = "temporal"):
        self.n_components = n_components
        self.variance = variance
        self.representation = representation
        self.random_state = random_state
        self.max_iter = max_iter
        self.tol = tol
        self.independence = independence

    def get_params(self) -> dict:
        return {"n_components": self.n_components, "variance": self.variance,
                "representation": self.representation, "random_state": self.random_state,
                "max_iter": self.max_iter, "tol": self.tol, "independence": self.independence}

    def fit(self, data) -> "MotionICA":
        """Decompose a Motion, a PointMotion, a FeatureData (e.g. from ``join``) or a matrix."""
        fd = features(data, self.representation)
        x = fd.x
        principal = None
        if self.n_components is None:
            if not 0 < self.variance <= 1:
                raise RteditError(f"variance share must be in (0, 1], got {self.variance}")
            principal = principal_variances(x)
            k = components_for_variance(principal[1], self.variance)
        else:
            k = int(self.n_components)
        if not 1 <= k <= min(x.shape):
            raise RteditError(f"number of components must be between 1 and {min(x.shape)} "
                              f"(frames and dims of the data), got {k}")
        if self.independence not in INDEPENDENCE:
            raise RteditError(f"independence must be one of {', '.join(INDEPENDENCE)}, not {self.independence!r}")
        white = whiten(x, k, principal)
        if self.independence == "temporal":
            w, n_iter, converged, retries = self._rotation(white.scores)
            mixing = white.dewhiten @ w.T
            sources = white.scores @ w.T
            own = np.sum(mixing ** 2, axis=0)
        else:
            mixing, sources, own, n_iter, converged, retries = self._spatial(white)
        total = np.sum(white.variances)
        explained = own / total if total > 0 else np.zeros(k)
        order = np.argsort(-explained, kind="stable")
        mixing, sources, explained = mixing[:, order], sources[:, order], explained[order]
        peak = mixing[np.argmax(np.abs(mixing), axis=0), np.arange(k)]
        sign = np.where(peak < 0, -1.0, 1.0)
        self.mean_ = white.mean
        self.mixing_ = mixing * sign
        self.sources_ = sources * sign
        self.explained_variance_ = explained
        self.n_iter_ = n_iter
        self.converged_ = bool(converged)
        self.retries_ = retries
        self.data_ = fd
        self._unmixing = None
        return self

    def _rotation(self, z: np.ndarray, w_init: np.ndarray | None = None, contrast: str = "logcosh") -> tuple:
        """FastICA on whitened samples ``z``, retried in the stated ways when it does not converge."""
        seed = int(self.random_state)
        w, n_iter, converged = fastica(z, seed=seed, max_iter=self.max_iter, tol=self.tol, w_init=w_init,
                                       contrast=contrast)
        retries = []
        if not converged:
            w, n_iter2, converged = fastica(z, seed=seed, max_iter=5 * self.max_iter, tol=self.tol, w_init=w,
                                            contrast=contrast)
            n_iter += n_iter2
            retries.append(f"continued from the last estimate for up to {5 * self.max_iter} more iterations")
        if not converged:
            w, n_iter3, converged = fastica(z, seed=seed + 1009, max_iter=5 * self.max_iter, tol=self.tol,
                                            contrast=contrast)
            n_iter += n_iter3
            retries.append(f"restarted from another random rotation (seed {seed + 1009})")
        if retries:
            outcome = "converged" if converged else "did not converge; results may be a local optimum"
            warnings.warn(f"FastICA did not converge in {self.max_iter} iterations: "
                          + "; then ".join(retries) + f"; {outcome}", ConvergenceWarning, stacklevel=3)
        return w, n_iter, converged, retries

    def _best_start(self, z: np.ndarray) -> np.ndarray:
        """The best of :data:`SPATIAL_STARTS` FastICA runs from random rotations, by FastICA's own contrast.

        Symmetric FastICA has local optima: on the built-in explosion at
        k = 5 one start in three or four ends with the wind's drift spread
        over two components (|r| 0.83-0.92 with it instead of 0.99), and
        that one has the lowest negentropy.
        """
        seed = int(self.random_state)
        best, best_c = None, -np.inf
        for start in range(SPATIAL_STARTS):
            w, _, _ = fastica(z, seed=seed + start, max_iter=self.max_iter, tol=self.tol, contrast=SPATIAL_CONTRAST)
            c = negentropy(z @ w.T, SPATIAL_CONTRAST)
            if c > best_c:
                best, best_c = w, c
        return best

    def _spatial(self, white) -> tuple:
        """Spatial ICA in the k principal components: maps independent over the dims.

        The dims' loadings on the principal time courses (rows of
        ``dewhiten``, ``d x k``) are the samples: centred over the dims and
        whitened (``T``), FastICA rotates them (``W``: the best of
        :data:`SPATIAL_STARTS` starts, on at most :data:`SPATIAL_SAMPLE`
        of the dims, then run to convergence); the maps are the
        loadings times ``T W^T`` (uncentred, so that the reconstruction is
        the principal one exactly) and the time courses the scores times
        ``(T W^T)^-T``, each scaled to unit variance.

        Returns mixing, sources, each component's variance accounted for
        (not yet a share), and FastICA's iterations, convergence and retries.
        """
        loadings = white.dewhiten
        centred = loadings - loadings.mean(axis=0)
        lam, vec = np.linalg.eigh(centred.T @ centred / centred.shape[0])
        if np.any(lam <= 1e-12 * max(lam.max(), 1e-300)):
            raise RteditError("the components' maps are degenerate over the dims (spatial ICA needs them "
                              "independent): use temporal independence or fewer components")
        t = (vec / np.sqrt(lam)) @ vec.T
        sample = centred
        if centred.shape[0] > SPATIAL_SAMPLE:  # the rotation is k x k: 20,000 samples fix it to about 1 %
            rng = np.random.default_rng(int(self.random_state))
            sample = centred[np.sort(rng.choice(centred.shape[0], SPATIAL_SAMPLE, replace=False))]
        z = sample @ t
        w, n_iter, converged, retries = self._rotation(z, self._best_start(z), SPATIAL_CONTRAST)
        transform = t @ w.T
        mixing = loadings @ transform
        back = np.linalg.inv(transform).T
        sources = white.scores @ back
        scale = sources.std(axis=0)
        # sum_t <xc(t), m_i u_i(t)> / n = m_i . (dewhiten @ back_i): the scores are orthonormal times sqrt(n)
        accounted = np.einsum("ij,ji->i", mixing.T @ loadings, back)
        return mixing * scale, sources / scale, accounted, n_iter, converged, retries

    def _check(self):
        if not hasattr(self, "mixing_"):
            raise NotFittedError("this MotionICA is not fitted yet: call fit() first")

    @property
    def n_components_(self) -> int:
        self._check()
        return self.mixing_.shape[1]

    @property
    def unmixing_(self) -> np.ndarray:
        """``(P A)^+`` of shape (k, n_dims)."""
        self._check()
        if self._unmixing is None:
            self._unmixing = np.linalg.pinv(self.mixing_)
        return self._unmixing

    def transform(self, data) -> np.ndarray:
        """Project data into the model: ``u = (P A)^+ (y - E{x})`` (the paper's 5.1.5).

        Returns
        -------
        ndarray of shape (n_frames, k)
        """
        self._check()
        x = self._matrix(data)
        return (x - self.mean_) @ self.unmixing_.T

    def inverse_transform(self, sources: np.ndarray) -> np.ndarray:
        """``E{x} + P A u`` of shape (n_frames, n_dims)."""
        self._check()
        return np.asarray(sources) @ self.mixing_.T + self.mean_

    def component_matrix(self, components, sources: np.ndarray | None = None) -> np.ndarray:
        """The paper's Eq. 3 / 8: ``E{x} + P A (u masked to ``components``)``.

        Parameters
        ----------
        components : int or sequence of int
            0-based component indices.
        sources : ndarray of shape (n_frames, k), optional
            Default the fitted ``sources_``.
        """
        self._check()
        idx = np.atleast_1d(np.asarray(components, dtype=int))
        if idx.size and (idx.min() < 0 or idx.max() >= self.n_components_):
            raise RteditError(f"component index out of range 0..{self.n_components_ - 1}: {idx.tolist()}")
        u = self.sources_ if sources is None else np.asarray(sources)
        return u[:, idx] @ self.mixing_[:, idx].T + self.mean_

    def component_motion(self, components):
        """Component motion(s) decoded against the fitted data (a Motion or PointMotion)."""
        return self.data_.decode(self.component_matrix(components))

    def reconstruction(self) -> np.ndarray:
        """The pure reconstruction from all components, shape (n_frames, n_dims)."""
        return self.inverse_transform(self.sources_)

    def _matrix(self, data) -> np.ndarray:
        if isinstance(data, np.ndarray):
            x = data
        else:
            fd = features(data, self.data_.representation if self.data_.representation in
                          ("points", "quaternions", "euler", "expmap") else self.representation)
            x = fd.x
        if x.ndim != 2 or x.shape[1] != self.mean_.shape[0]:
            raise RteditError(f"data have {x.shape[-1]} dims, the model {self.mean_.shape[0]}")
        return x
