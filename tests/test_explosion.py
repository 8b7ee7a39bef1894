"""The built-in explosion: a buoyant vortex ring (thermal) carrying particles, a mushroom cloud."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from rtedit.synth.explosion import (CORE, explosion, plume_shape, ring_velocity, self_induced_speed,
                                    source_velocity, thermal)

N = 4000  # particles: enough for percentiles, small enough for a quick test


@pytest.fixture(scope="module")
def cloud():
    return explosion(N, seed=3)


def test_deterministic_for_a_seed(cloud):
    again = explosion(N, seed=3)
    np.testing.assert_array_equal(again.positions, cloud.positions)
    for key in ("temperature", "age"):
        np.testing.assert_array_equal(again.attributes[key], cloud.attributes[key])
    np.testing.assert_array_equal(again.alive_mask, cloud.alive_mask)
    other = explosion(N, seed=4)
    assert not np.allclose(other.positions[-1], cloud.positions[-1])


def test_what_it_holds(cloud):
    assert cloud.kind == "particles" and cloud.units == "m" and cloud.fps == 33.0
    assert cloud.positions.shape == (120, N, 3) and np.isfinite(cloud.positions).all()
    np.testing.assert_array_equal(cloud.ids, np.arange(N))
    assert set(cloud.attributes) == {"temperature", "age"}
    # particles are born over the first 0.2 s; before birth each sits at its birth position, aged 0
    birth, death = cloud.lifetimes()
    assert birth.min() == 0 and 1 <= birth.max() <= 7 and (death == 119).all()
    alive, age = cloud.alive_mask, cloud.attributes["age"]
    late = np.flatnonzero(birth == birth.max())[0]
    b = birth[late]
    assert not alive[:b, late].any() and alive[b:, late].all()
    np.testing.assert_array_equal(cloud.positions[:b + 1, late], np.repeat(cloud.positions[b:b + 1, late], b + 1, 0))
    assert (age[:b + 1, late] == 0).all() and age[-1, late] == pytest.approx((119 - b) / 33.0, rel=1e-5)
    # the fireball is hot and cools with time; the dust stays near the air's temperature
    t = cloud.attributes["temperature"]
    assert t[0].max() > 1500 and (t >= 289.9).all()
    assert np.median(t[-1]) < np.median(t[10]) < np.median(t[1])


def test_no_particle_below_the_ground(cloud):
    assert cloud.positions[..., 1].min() >= 0.0
    strong = explosion(1000, burst=3000.0, buoyancy=400.0, seed=1)
    assert strong.positions[..., 1].min() >= 0.0


def test_top_and_cap_grow_over_the_first_half(cloud):
    shapes = [plume_shape(cloud, f) for f in range(10, 61, 10)]
    tops = [s["top"] for s in shapes]
    caps = [s["cap_radius"] for s in shapes]
    assert np.all(np.diff(tops) > 0.5), tops
    assert np.all(np.diff(caps) > 0.2), caps
    assert tops[-1] > 3 * tops[0]


def test_a_mushroom_cap_on_a_stem_at_mid_sequence(cloud):
    s = plume_shape(cloud, 60)
    assert s["ratio"] >= 2.0, s
    assert s["stem_count"] >= 0.02 * N and s["cap_count"] >= 0.1 * N, s  # both are there


def test_parameters_do_what_they_say():
    base = explosion(1500, seed=0)
    light = explosion(1500, seed=0, buoyancy=80.0)
    still = explosion(1500, seed=0, wind=0.0)
    wide = explosion(1500, seed=0, entrainment=0.4)
    assert plume_shape(light, 119)["top"] < 0.8 * plume_shape(base, 119)["top"]
    drift = base.positions[-1, :, 0].mean() - base.positions[0, :, 0].mean()
    assert drift > 2.0 and abs(still.positions[-1, :, 0].mean()) < 0.3
    assert plume_shape(wide, 60)["cap_radius"] > 1.2 * plume_shape(base, 60)["cap_radius"]
    for tiny in (1, 2):  # one particle born late: nothing moves before it
        assert explosion(tiny).positions.shape == (120, tiny, 3)
    once = explosion(500, emission=0.0)
    assert once.alive is None and (once.attributes["age"][0] == 0).all()


def test_ring_velocity_is_the_regularised_biot_savart_integral():
    g, radius, height, a = 50.0, 2.0, 3.0, CORE * 2.0
    for r, y in [(0.0, 1.0), (0.5, 3.3), (2.0, 3.0), (3.5, 1.0), (1e-3, 6.0)]:
        d = lambda p: r * r + radius * radius + (y - height) ** 2 + a * a - 2 * r * radius * np.cos(p)
        ur = quad(lambda p: radius * np.cos(p) * (y - height) / d(p) ** 1.5, 0, 2 * np.pi)[0] * g / (4 * np.pi)
        uy = quad(lambda p: (radius ** 2 - radius * r * np.cos(p)) / d(p) ** 1.5, 0, 2 * np.pi)[0] * g / (4 * np.pi)
        np.testing.assert_allclose(ring_velocity(r, y, radius, height, g, a), (ur, uy), rtol=1e-7, atol=1e-9)
    # the source's outflow through a sphere round it is its strength (far outside its core)
    ur, uy = source_velocity(np.array([30.0]), np.array([1.0]), 1.0, 100.0)
    assert 4 * np.pi * 30.0 ** 2 * ur[0] == pytest.approx(100.0, rel=1e-3) and abs(uy[0]) < 1e-12


def test_the_ring_follows_its_equations():
    th = thermal(120, 33.0, buoyancy=160.0, cooling=1.5, entrainment=0.25, wind=0.0, wind_start=1.8)
    np.testing.assert_allclose(th.circulation, 160.0 * 1.5 * (1 - np.exp(-th.time / 1.5)))
    np.testing.assert_allclose(th.speed, self_induced_speed(th.circulation, th.radius))
    # dR/dt = alpha U, so R - R0 = alpha (height - height0)
    np.testing.assert_allclose(th.radius - th.radius[0], 0.25 * (th.height - th.height[0]), rtol=1e-6)
    rise = np.diff(th.height) * 33.0
    np.testing.assert_allclose(rise[1:], 0.5 * (th.speed[1:-1] + th.speed[2:]), rtol=0.02)
    assert (th.offset == 0).all()


def test_demo_explosion_writes_files_that_read_back(tmp_path, capsys):
    import json

    from rtedit.cli import main
    from rtedit.io import load
    out = tmp_path / "demo"
    assert main(["demo", "explosion", "--out", str(out), "--particles", "600", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["particles"], info["frames"], info["fps"]) == (600, 120, 33.0)
    assert info["cap_stem_ratio_mid"] >= 2.0
    files = sorted(p.name for p in out.iterdir())
    assert files == [f"explosion.{i:04d}.ply" for i in range(1, 121)] + ["explosion.npz"]
    npz, ply = load(out / "explosion.npz"), load(out / "explosion.0001.ply")
    made = explosion(600, seed=0)
    for got in (npz, ply):  # the simulation moves float32 particles: the PLY's floats hold them exactly
        np.testing.assert_array_equal(got.positions, made.positions)
        np.testing.assert_array_equal(got.alive_mask, made.alive_mask)
        np.testing.assert_array_equal(got.ids, made.ids)
        np.testing.assert_array_equal(got.attributes["temperature"], made.attributes["temperature"])
        assert got.kind == "particles" and got.fps == 33.0 and got.units == "m"
    assert main(["info", str(out / "explosion.####.ply")]) == 0
    text = capsys.readouterr().out
    for expect in ("particles 600", "120 at 33 fps", "attribute temperature", "attribute age", "born after"):
        assert expect in text, text
    assert main(["demo", "explosion", "--out", str(out), "--particles", "600"]) == 1
    assert "file exists; use --force" in capsys.readouterr().err
    assert main(["demo", "explosion", "--out", str(out), "--particles", "600", "--force"]) == 0
    assert main(["demo", "--out", str(tmp_path / "g"), "--particles", "5"]) == 2
