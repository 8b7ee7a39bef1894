"""BVH reading checked against answers computed by hand and by an independent FK."""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rtedit.io.bvh_reader import parse_bvh, read_bvh, read_bvh_file
from rtedit.motion.kinematics import positions

DATA = Path(__file__).parent / "data"


def test_tiny_file_positions_by_hand():
    m = read_bvh(DATA / "tiny.bvh")
    assert m.skeleton.names == ("Hips", "Chest", "Chest_End", "Leg", "Leg_End")
    assert m.fps == 2.0
    p = positions(m)
    # Frame 0: rest pose.
    np.testing.assert_allclose(p[0], [[0, 0, 0], [0, 2, 0], [0, 3, 0], [1, 0, 0], [1, -3, 0]], atol=1e-12)
    # Frame 1: root at (1,2,3) turned 90 deg about Z (x->y, y->-x); the leg turned 90 deg about X (y->z).
    np.testing.assert_allclose(p[1], [[1, 2, 3], [-1, 2, 3], [-2, 2, 3], [1, 3, 3], [1, 3, 0]], atol=1e-12)


def _chain_text(orders: list[str], channels: list[int], angles: np.ndarray, offsets: np.ndarray) -> str:
    """A chain of joints, joint k with ``channels[k]`` channels (0, 3 or 6)."""
    lines = ["HIERARCHY"]
    for k, (order, n) in enumerate(zip(orders, channels)):
        tab = "\t" * k
        lines.append(f"{tab}{'ROOT' if k == 0 else 'JOINT'} J{k}")
        lines.append(f"{tab}{{")
        lines.append(f"{tab}\tOFFSET {' '.join(f'{v:.6f}' for v in offsets[k])}")
        names = {0: [], 3: [f"{a}rotation" for a in order],
                 6: ["Xposition", "Yposition", "Zposition"] + [f"{a}rotation" for a in order]}[n]
        lines.append(f"{tab}\tCHANNELS {n} {' '.join(names)}".rstrip())
    k = len(orders)
    lines += ["\t" * k + "End Site", "\t" * k + "{", "\t" * k + "\tOFFSET 0.5 0.25 1.0", "\t" * k + "}"]
    for k in reversed(range(len(orders))):
        lines.append("\t" * k + "}")
    lines += ["MOTION", f"Frames: {angles.shape[0]}", "Frame Time: 0.0333333"]
    lines += [" ".join(f"{v:.6f}" for v in row) for row in angles]
    return "\n".join(lines) + "\n"


def _independent_fk(orders, channels, values, offsets):
    """Joint positions by 4x4 matrices and scipy, a separate code path from rtedit's."""
    out = []
    for row in values:
        m = np.eye(4)
        col = 0
        pts = []
        for order, n, off in zip(orders, channels, offsets):
            local = np.eye(4)
            local[:3, 3] = off
            if n == 6:
                local[:3, 3] = row[col:col + 3]
                col += 3
            if n:
                local[:3, :3] = Rotation.from_euler(order, row[col:col + 3], degrees=True).as_matrix()
                col += 3
            m = m @ local
            pts.append(m[:3, 3].copy())
        end = m @ np.array([0.5, 0.25, 1.0, 1.0])
        pts.append(end[:3])
        out.append(pts)
    return np.array(out)


@pytest.mark.parametrize("order", ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"])
def test_every_rotation_order_matches_independent_fk(order):
    rng = np.random.default_rng(zlib.crc32(order.encode()))  # the same data in every process
    orders = [order, order[::-1], order, order[1:] + order[0]]
    channels = [6, 3, 3, 3]
    offsets = np.round(rng.normal(size=(4, 3)), 6)
    n_values = sum(channels)
    values = np.round(rng.uniform(-170, 170, size=(7, n_values)), 6)
    text = _chain_text(orders, channels, values, offsets)
    m = parse_bvh(text).channel_values
    np.testing.assert_allclose(m, values)
    from rtedit.motion.channels import motion_from_channels
    bvh = parse_bvh(text)
    motion = motion_from_channels(bvh.skeleton, bvh.channel_values, 30.0)
    assert [motion.skeleton.rotation_order(j) for j in range(4)] == orders
    np.testing.assert_allclose(positions(motion), _independent_fk(orders, channels, values, offsets), atol=1e-9)


def test_inner_joints_with_zero_and_six_channels():
    rng = np.random.default_rng(7)
    orders = ["ZYX", "XYZ", "YZX", "ZXY", "XZY"]
    channels = [6, 0, 6, 3, 0]
    offsets = np.round(rng.normal(size=(5, 3)), 6)
    values = np.round(rng.uniform(-90, 90, size=(5, sum(channels))), 6)
    text = _chain_text(orders, channels, values, offsets)
    bvh = parse_bvh(text)
    assert bvh.skeleton.channels[1] == ()
    assert bvh.skeleton.position_axes(2) == "XYZ"
    from rtedit.motion.channels import motion_from_channels
    motion = motion_from_channels(bvh.skeleton, bvh.channel_values, 30.0)
    np.testing.assert_allclose(positions(motion), _independent_fk(orders, channels, values, offsets), atol=1e-9)


def test_line_endings_tabs_spaces_and_number_forms(tmp_path):
    text = (DATA / "tiny.bvh").read_text()
    variants = {
        "crlf": text.replace("\n", "\r\n"),
        "mixed": text.replace("\n", "\r\n", 5),
        "spaces": text.replace("\t", "    "),
        "numbers": text.replace("Frame Time: .5", "Frame Time: 0.50").replace(
            "0 0 0 0 0 0 0 0 0 0 0 0", "-0 .0 0e0 -0.0 +0 0 0 0 0 0.000 -.0 0"),
    }
    ref = positions(read_bvh(DATA / "tiny.bvh"))
    for name, body in variants.items():
        path = tmp_path / f"{name}.bvh"
        path.write_bytes(body.encode())
        np.testing.assert_allclose(positions(read_bvh(path)), ref, atol=1e-12, err_msg=name)


def test_frame_time_text_is_kept():
    assert read_bvh_file(DATA / "tiny.bvh").frame_time_text == ".5"
