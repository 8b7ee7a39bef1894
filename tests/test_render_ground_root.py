"""Game rigs in the renderer: left and right are the sides of the role chains, whatever the joints are called."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from test_roles import CONVENTIONS, build
from rtedit.io import load
from rtedit.motion.roles import SIDE_ROLES, rest_points, roles_of
from rtedit.motion.skeleton import Skeleton
from rtedit.render.tracks import joint_sides, skeleton_topology

WALK = "bandai/dataset-1_walk_normal_001.bvh"


# --- left and right -----------------------------------------------------------------------------------

def test_a_bandai_rig_has_the_sides_of_cmu_role_by_role(mocap):
    bandai = load(clip_path(mocap, WALK)).skeleton
    cmu = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    sb, sc = joint_sides(bandai), joint_sides(cmu)
    rb, rc = roles_of(bandai), roles_of(cmu)
    shared = [r for r in rb.joints if r in rc.joints]
    assert set(SIDE_ROLES) <= set(shared)
    for role in shared:
        assert sb[rb[role]] == sc[rc[role]], role
        assert sc[rc[role]] == (1 if role.startswith("left_") else -1 if role.startswith("right_") else 0), role
    # Every drawn joint hanging below a side's role is on that side (toes, hands), the rest centre.
    joints, _, sides, _ = skeleton_topology(bandai)
    for j, s in zip(joints, sides):
        name = bandai.names[j]
        assert s == (1 if name.endswith("_L") else -1 if name.endswith("_R") else 0), name


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_sides_are_the_sides_of_the_body_on_every_convention(convention):
    """Mixamo's ``mixamorig:LeftArm``, Unreal's ``thigh_l``, Biped's ``Bip01 L Thigh``...: left is where the body's left is.

    The built skeletons face +Z with their left at +X, so a drawn joint's side
    is the sign of its rest X (0 on the midline), whatever its name.
    """
    sk = build(CONVENTIONS[convention][0]())
    joints, _, sides, _ = skeleton_topology(sk)
    x = rest_points(sk)[joints, 0]
    expected = np.where(np.abs(x) < 1e-9, 0, np.sign(x)).astype(int)
    wrong = [(sk.names[j], int(s), int(e)) for j, s, e in zip(joints, sides, expected) if s != e]
    assert not wrong, wrong
    assert (sides > 0).sum() == (sides < 0).sum() >= 8


def test_joints_no_role_speaks_for_take_their_side_from_the_name(mocap):
    """Eyes on the head: no role chain holds them, so their names decide."""
    sk = load(clip_path(mocap, "cmu/35_01.bvh")).skeleton
    head = sk.index("Head")
    n = sk.n_joints
    eyes = Skeleton(sk.names + ("LeftEye", "REye"), np.concatenate([sk.parents, [head, head]]),
                    np.concatenate([sk.offsets, [[3, 5, 8], [-3, 5, 8]]]), sk.channels + (("Xrotation",),) * 2,
                    sk.end_sites + (False, False))
    sides = joint_sides(eyes)
    assert sides[n] == 1 and sides[n + 1] == -1 and sides[head] == 0
    np.testing.assert_array_equal(sides[:n], joint_sides(sk))
