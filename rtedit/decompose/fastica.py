"""PCA whitening and symmetric FastICA on a frames x dims matrix.

Whitening picks the cheaper eigenproblem: the dims x dims covariance when
dims <= frames, the frames x frames Gram matrix ``Xc Xc^T`` when dims exceed
frames (particles, dense face markers). On the Gram route the centred matrix
is never made: the Gram matrix is summed over blocks of columns, each centred
on its own (so no cancellation between a large mean and a small motion), and
the principal directions are ``X^T V`` less the mean's share, so time grows
with ``frames^2 x dims`` and memory with one block, never with dims squared.
100,000 particles x 120 frames (300,000 dims) whiten in about 0.2 s.
FastICA is the parallel (symmetric) algorithm with the logcosh contrast, as
in Hyvarinen's FastICA and scikit-learn, run on the small whitened matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.errors import RteditError


@dataclass(frozen=True)
class Whitening:
    """Result of :func:`whiten`.

    Attributes
    ----------
    mean : ndarray of shape (n_dims,)
    scores : ndarray of shape (n_frames, k)
        Whitened principal scores (unit variance, uncorrelated).
    dewhiten : ndarray of shape (n_dims, k)
        ``X - mean ~ scores @ dewhiten.T`` (principal directions times
        their standard deviations: the paper's ``P`` up to scaling).
    variances : ndarray of shape (min(n_frames, n_dims),)
        Every principal variance, largest first.
    """

    mean: np.ndarray
    scores: np.ndarray
    dewhiten: np.ndarray
    variances: np.ndarray


GRAM_BLOCK = 1 << 19
"""Entries of ``X`` centred at a time on the Gram route (4 MB of float64: a block stays in cache)."""


def centred_gram(x: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """``(X - mean) (X - mean)^T`` of shape (n_frames, n_frames), summed over blocks of columns.

    Each block is centred on its own, so memory holds one block beside ``x``
    and the sum keeps the precision of the centred data.
    """
    n, d = x.shape
    gram = np.zeros((n, n))
    step = max(1, GRAM_BLOCK // max(n, 1))
    for start in range(0, d, step):
        block = x[:, start:start + step] - mean[start:start + step]
        gram += block @ block.T
    return gram


def _matrix(x) -> np.ndarray:
    x = np.asarray(x)
    return x if x.dtype == np.float64 else x.astype(np.float64)


def principal_variances(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigen-decomposition of the centred data by the cheaper route.

    Returns
    -------
    mean : ndarray of shape (n_dims,)
    variances : ndarray of shape (r,)
        Principal variances, largest first (``r = min(n_frames, n_dims)``).
    basis : ndarray
        Eigenvectors: of the Gram matrix, shape (n_frames, r), when
        ``n_dims > n_frames``; else of the covariance, shape (n_dims, r).
    """
    x = _matrix(x)
    n, d = x.shape
    mean = x.mean(axis=0)
    if d > n:
        lam, vec = np.linalg.eigh(centred_gram(x, mean))
    else:
        xc = x - mean
        lam, vec = np.linalg.eigh(xc.T @ xc)
    order = np.argsort(lam)[::-1]
    return mean, np.maximum(lam[order], 0.0) / n, vec[:, order]


def whiten(x: np.ndarray, k: int, principal: tuple | None = None) -> Whitening:
    """Centre ``x`` and whiten its ``k`` leading principal components.

    Parameters
    ----------
    x : ndarray of shape (n_frames, n_dims)
    k : int
    principal : tuple, optional
        :func:`principal_variances` of ``x`` when already computed.
    """
    x = _matrix(x)
    n, d = x.shape
    mean, variances, basis = principal_variances(x) if principal is None else principal
    lam = variances[:k]
    if np.any(lam <= 1e-12 * max(variances[0], 1e-300)):
        rank = int(np.sum(variances > 1e-12 * max(variances[0], 1e-300)))
        raise RteditError(f"{k} components asked for, but the data hold only {rank} independent directions "
                          f"of variance ({n} frames x {d} dims): use at most {rank}")
    if d > n:
        scores = basis[:, :k] * np.sqrt(n)
        # (X - 1 mean^T)^T scores / n, without making X - 1 mean^T
        dewhiten = (x.T @ scores - np.outer(mean, scores.sum(axis=0))) / n
    else:
        directions = basis[:, :k]
        scores = (x - mean) @ directions / np.sqrt(lam)
        dewhiten = directions * np.sqrt(lam)
    return Whitening(mean, scores, dewhiten, variances)


def _symmetric_decorrelation(w: np.ndarray) -> np.ndarray:
    s, u = np.linalg.eigh(w @ w.T)
    s = np.maximum(s, np.finfo(w.dtype).tiny)
    return (u * (1.0 / np.sqrt(s))) @ u.T @ w


CONTRASTS = ("logcosh", "exp")


def _nonlinearity(y: np.ndarray, contrast: str) -> tuple[np.ndarray, np.ndarray]:
    """``g(y)`` and the mean of ``g'(y)`` per row for FastICA's contrast ``G``."""
    if contrast == "logcosh":  # G = log cosh y
        g = np.tanh(y)
        return g, (1.0 - g * g).mean(axis=1)
    e = np.exp(-0.5 * y * y)  # G = -exp(-y^2 / 2): for strongly super-Gaussian sources (Hyvarinen 1999)
    return y * e, ((1.0 - y * y) * e).mean(axis=1)


_GAUSSIAN = {"logcosh": 0.37456720749, "exp": -1.0 / np.sqrt(2.0)}
"""E{G(v)} for a standard normal v."""


def negentropy(y: np.ndarray, contrast: str = "logcosh") -> float:
    """FastICA's negentropy approximation summed over the columns of ``y``: sum_i (E{G(y_i)} - E{G(v)})^2."""
    if contrast == "logcosh":
        values = np.logaddexp(y, -y) - np.log(2.0)  # log cosh without overflow
    else:
        values = -np.exp(-0.5 * y * y)
    return float(np.sum((values.mean(axis=0) - _GAUSSIAN[contrast]) ** 2))


def fastica(z: np.ndarray, *, seed: int, max_iter: int = 200, tol: float = 1e-4,
            w_init: np.ndarray | None = None, contrast: str = "logcosh") -> tuple[np.ndarray, int, bool]:
    """Unmixing rotation of whitened data by symmetric FastICA.

    Parameters
    ----------
    z : ndarray of shape (n_samples, k)
        Whitened data.
    seed : int
        Seeds the random initial rotation.
    contrast : {"logcosh", "exp"}
        ``G(y) = log cosh y`` (the general-purpose choice, scikit-learn's
        default) or ``-exp(-y^2 / 2)`` (for strongly super-Gaussian
        sources, such as the maps of a particle motion).

    Returns
    -------
    w : ndarray of shape (k, k)
        Orthogonal unmixing matrix: sources are ``z @ w.T``.
    n_iter : int
    converged : bool
    """
    n, k = z.shape
    zt = np.ascontiguousarray(z.T)
    if w_init is None:
        w_init = np.random.default_rng(seed).normal(size=(k, k))
    w = _symmetric_decorrelation(np.asarray(w_init, dtype=np.float64))
    for it in range(1, max_iter + 1):
        g, g_prime = _nonlinearity(w @ zt, contrast)
        w_new = _symmetric_decorrelation(g @ z / n - g_prime[:, None] * w)
        change = np.max(np.abs(np.abs(np.einsum("ij,ij->i", w_new, w)) - 1.0))
        w = w_new
        if change < tol:
            return w, it, True
    return w, max_iter, False
