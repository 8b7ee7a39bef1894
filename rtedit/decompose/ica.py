"""``MotionICA``: the paper's decomposition ``x = E{x} + P A u`` as an estimator.

Follows scikit-learn's estimator conventions: the constructor only stores
arguments, ``fit`` does the work, fitted attributes end in ``_``.
Components come out ordered by the variance each reconstructs (largest
first) with a fixed sign (each mixing column's largest entry positive), so
the same seed gives the same numbers and component 3 stays component 3.
"""

from __future__ import annotations

import warnings

import numpy as np

from rtedit.decompose.fastica import fastica, principal_variances, whiten
from rtedit.decompose.features import features
from rtedit.errors import RteditError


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

    Attributes
    ----------
    mean_ : ndarray of shape (n_dims,)
        ``E{x}``.
    mixing_ : ndarray of shape (n_dims, k)
        The paper's ``P A``: ``X ~ sources_ @ mixing_.T + mean_``.
    sources_ : ndarray of shape (n_frames, k)
        ``u(t)``, unit variance.
    explained_variance_ : ndarray of shape (k,)
        Share of the data's variance each component reconstructs.
    n_iter_ : int
    converged_ : bool
    retries_ : list of str
        What was done when FastICA did not converge at first.
    data_ : FeatureData
        The fitted data (matrix, frame ranges, how to decode).
    """

    def __init__(self, n_components: int | None = None, *, variance: float = 0.95,
                 representation: str = "points", random_state: int = 0, max_iter: int = 200,
                 tol: float = 1e-4):
        self.n_components = n_components
        self.variance = variance
        self.representation = representation
        self.random_state = random_state
        self.max_iter = max_iter
        self.tol = tol

    def get_params(self) -> dict:
        return {"n_components": self.n_components, "variance": self.variance,
                "representation": self.representation, "random_state": self.random_state,
                "max_iter": self.max_iter, "tol": self.tol}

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
        white = whiten(x, k, principal)
        seed = int(self.random_state)
        w, n_iter, converged = fastica(white.scores, seed=seed, max_iter=self.max_iter, tol=self.tol)
        retries = []
        if not converged:
            w, n_iter2, converged = fastica(white.scores, seed=seed, max_iter=5 * self.max_iter, tol=self.tol,
                                            w_init=w)
            n_iter += n_iter2
            retries.append(f"continued from the last estimate for up to {5 * self.max_iter} more iterations")
        if not converged:
            w, n_iter3, converged = fastica(white.scores, seed=seed + 1009, max_iter=5 * self.max_iter, tol=self.tol)
            n_iter += n_iter3
            retries.append(f"restarted from another random rotation (seed {seed + 1009})")
        if retries:
            outcome = "converged" if converged else "did not converge; results may be a local optimum"
            warnings.warn(f"FastICA did not converge in {self.max_iter} iterations: "
                          + "; then ".join(retries) + f"; {outcome}", ConvergenceWarning, stacklevel=2)

        mixing = white.dewhiten @ w.T
        sources = white.scores @ w.T
        total = np.sum(white.variances)
        explained = np.sum(mixing ** 2, axis=0) / total if total > 0 else np.zeros(k)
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
