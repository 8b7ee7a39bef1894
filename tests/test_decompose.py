"""MotionICA against known answers."""

from __future__ import annotations


import numpy as np
import pytest

from rtedit.decompose import ConvergenceWarning, MotionICA, join
from rtedit.decompose.fastica import whiten
from rtedit.synth import generate


def _sources(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 8, n)
    return np.c_[np.sin(2 * t), np.sign(np.sin(3 * t)), (t * 1.7) % 2 - 1, np.sin(5 * t) ** 3, rng.laplace(size=n)]


def _recovery(true: np.ndarray, found: np.ndarray) -> np.ndarray:
    k = true.shape[1]
    c = np.abs(np.corrcoef(true.T, found.T)[:k, k:])
    return c.max(axis=1)


@pytest.mark.parametrize("dims", [60, 6000])  # covariance path and Gram path
def test_known_sources_are_recovered(dims):
    rng = np.random.default_rng(1)
    s = _sources(400 if dims == 60 else 200)
    x = s @ rng.normal(size=(dims, 5)).T + 0.01 * rng.normal(size=(s.shape[0], dims))
    model = MotionICA(5).fit(x)
    assert model.converged_
    assert _recovery(s, model.sources_).min() >= 0.95
    np.testing.assert_allclose(model.sources_.std(axis=0), 1.0, atol=1e-9)


def test_gram_and_covariance_whitening_agree():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(50, 40)) @ rng.normal(size=(40, 40))
    a = whiten(x, 6)
    b = whiten(np.c_[x, np.zeros((50, 20))], 6)  # 60 dims > 50 frames: the Gram route
    np.testing.assert_allclose(np.abs(a.scores), np.abs(b.scores), atol=1e-8)


def test_deterministic_order_and_sign():
    fd = join([generate("walk"), generate("sneak")])
    a, b = MotionICA(4, random_state=3).fit(fd), MotionICA(4, random_state=3).fit(fd)
    np.testing.assert_array_equal(a.sources_, b.sources_)
    assert np.all(np.diff(a.explained_variance_) <= 0)
    peaks = a.mixing_[np.argmax(np.abs(a.mixing_), axis=0), np.arange(4)]
    assert np.all(peaks > 0)


def test_variance_rule_picks_the_smallest_k():
    fd = join([generate("walk")])
    model = MotionICA(variance=0.9).fit(fd)
    from rtedit.decompose.fastica import principal_variances
    _, var, _ = principal_variances(fd.x)
    share = np.cumsum(var) / var.sum()
    k = model.n_components_
    assert share[k - 1] >= 0.9 > share[k - 2]


def test_non_convergence_warns_and_retries():
    fd = join([generate("walk"), generate("run")])
    with pytest.warns(ConvergenceWarning, match="continued from the last estimate"):
        model = MotionICA(5, max_iter=1).fit(fd)
    assert model.retries_


def test_reconstruction_identities():
    model = MotionICA(4).fit(join([generate("walk"), generate("sneak")]))
    x = model.data_.x
    pure = model.reconstruction()
    # Pure reconstruction = input minus what PCA dropped.
    xc = x - model.mean_
    q, _ = np.linalg.qr(model.mixing_)
    np.testing.assert_allclose(pure - model.mean_, xc @ q @ q.T, atol=1e-8)
    # Sum of component motions minus (k - 1) means is the pure reconstruction.
    total = sum(model.component_matrix([i]) for i in range(4)) - 3 * model.mean_
    np.testing.assert_allclose(total, pure, atol=1e-9)
    # Projection of the training data gives back its sources.
    np.testing.assert_allclose(model.transform(x), model.sources_, atol=1e-8)


def test_component_motion_is_motion_data_and_projects_back(tmp_path):
    from rtedit.decompose.project_into import project_into
    from rtedit.io import load
    from rtedit.io.bvh_writer import write_bvh
    model = MotionICA(4).fit(join([generate("walk"), generate("sneak")]))
    comp = 1
    motion = model.component_motion(comp)  # Eq. 3, decoded to joint rotations
    path = tmp_path / "component.bvh"
    write_bvh(motion, path)
    u = project_into(model, load(path)).sources_
    c = abs(np.corrcoef(u[:, comp], model.sources_[:, comp])[0, 1])
    assert c > 0.95
    others = np.delete(u, comp, axis=1)
    assert np.abs(others).mean() < 0.35 * np.abs(u[:, comp]).mean()
