"""OpenFace 2.x CSV landmark tracks read as 68 markers, gaps filled or refused, mapped onto the ICT face."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rtedit.errors import PointFileError
from rtedit.io import load
from rtedit.io.openface import LANDMARK_NAMES, GapFilledWarning, read_openface_csv

FPS = 30.0


def header() -> list:
    """OpenFace FeatureExtraction's columns (a shortened gaze and AU block)."""
    cols = ["frame", "face_id", "timestamp", "confidence", "success", "gaze_0_x", "gaze_0_y", "gaze_0_z",
            "pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz"]
    cols += [f"x_{i}" for i in range(68)] + [f"y_{i}" for i in range(68)]
    cols += [f"X_{i}" for i in range(68)] + [f"Y_{i}" for i in range(68)] + [f"Z_{i}" for i in range(68)]
    return cols + ["AU01_r", "AU12_r"]


def camera_landmarks(frames: int) -> np.ndarray:
    """(frames, 68, 3) in mm, camera coordinates (y down, z away): the ICT face's landmarks opening the jaw,
    600 mm in front of the camera."""
    from rtedit.face import load_default_face
    face = load_default_face()
    jaw = np.linspace(0.0, 1.0, frames)
    w = np.zeros((frames, len(face.expression_names)))
    w[:, face.expression_index("jawOpen")] = jaw
    cm = face.deform(w, vertices=face.landmarks_multipie68)  # Y up, looking along +Z
    return cm * 10.0 * np.array([1.0, -1.0, -1.0]) + (15.0, -30.0, 600.0)


def write_csv(path, landmarks, success=None, *, spaces=True):
    n = len(landmarks)
    success = np.ones(n, int) if success is None else np.asarray(success)
    sep = ", " if spaces else ","
    lines = [sep.join(header())]
    for f in range(n):
        lm = landmarks[f] if success[f] else np.zeros((68, 3))
        row = [f"{f + 1}", "0", f"{f / FPS:.3f}", f"{0.98 if success[f] else 0.0}", f"{success[f]}",
               "0.1", "0.2", "-0.97", "15", "-30", "600", "0.01", "0.02", "0.03"]
        row += ["320.0"] * 68 + ["240.0"] * 68
        row += [f"{v:.4f}" for v in lm[:, 0]] + [f"{v:.4f}" for v in lm[:, 1]] + [f"{v:.4f}" for v in lm[:, 2]]
        lines.append(sep.join(row + ["0.5", "1.2"]))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_track_with_leading_space_headers_reads_as_68_markers_in_cm_y_up(tmp_path):
    cam = camera_landmarks(12)
    points = read_openface_csv(write_csv(tmp_path / "take.csv", cam))
    assert points.n_points == 68 and points.n_frames == 12 and points.fps == pytest.approx(FPS, rel=2e-3)
    assert points.names == LANDMARK_NAMES and points.units == "cm"
    expected = cam * np.array([1.0, -1.0, -1.0]) / 10.0
    assert np.abs(points.positions - expected).max() < 1e-5
    # Y up: the brows above the chin; the face looks along +Z: the nose tip in front of the eye corners.
    p = points.positions[0]
    assert p[19, 1] > p[8, 1] and p[30, 2] > p[36, 2]
    assert set(points.regions) >= {"mouth", "upper_lip", "lower_lip", "jaw", "brows", "eyelids", "stable"}
    # Without the spaces after the commas too, and through rtedit.io.load by suffix and by content.
    plain = write_csv(tmp_path / "plain.csv", cam, spaces=False)
    assert np.array_equal(load(plain).positions, points.positions)
    sniffed = write_csv(tmp_path / "take.txt", cam)
    assert np.array_equal(load(sniffed).positions, points.positions)


def test_a_short_gap_is_filled_by_interpolation_and_said(tmp_path):
    cam = camera_landmarks(20)
    success = np.ones(20, int)
    success[7:10] = 0  # frames 8-10, 0.1 s
    with pytest.warns(GapFilledWarning, match="frames 8-10"):
        points = read_openface_csv(write_csv(tmp_path / "gap.csv", cam, success))
    truth = cam * np.array([1.0, -1.0, -1.0]) / 10.0
    for k in (7, 8, 9):
        s = (k - 6) / 4
        assert np.allclose(points.positions[k], (1 - s) * truth[6] + s * truth[10], atol=1e-5)
    assert np.allclose(points.positions[:7], truth[:7], atol=1e-5)
    # A gap at the start holds the first tracked frame.
    success = np.ones(20, int)
    success[:2] = 0
    with pytest.warns(GapFilledWarning, match="frames 1-2"):
        points = read_openface_csv(write_csv(tmp_path / "start.csv", cam, success))
    assert np.allclose(points.positions[0], truth[2], atol=1e-5)


def test_a_long_gap_is_refused_naming_the_frames_and_the_line(tmp_path):
    cam = camera_landmarks(40)
    success = np.ones(40, int)
    success[10:30] = 0  # frames 11-30: 0.67 s
    path = write_csv(tmp_path / "lost.csv", cam, success)
    with pytest.raises(PointFileError) as e:
        read_openface_csv(path)
    text = str(e.value)
    success_col = ", ".join(header()).index("success") + 1
    assert text.startswith(f"{path}:12:{success_col}: frames 11-30 (lines 12-31)"), text
    assert "0.67 s" in text and "0.25 s" in text
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GapFilledWarning)
        assert read_openface_csv(path, max_gap=1.0).n_frames == 40


def test_bad_values_and_missing_columns_say_where(tmp_path):
    cam = camera_landmarks(3)
    path = write_csv(tmp_path / "bad.csv", cam)
    lines = path.read_text().split("\n")
    fields = lines[2].split(", ")
    k = header().index("Y_5")
    fields[k] = "oops"
    lines[2] = ", ".join(fields)
    path.write_text("\n".join(lines))
    col = len(", ".join(fields[:k])) + 3
    with pytest.raises(PointFileError, match=rf"bad.csv:3:{col}: column 'Y_5': expected a number, found 'oops'"):
        read_openface_csv(path)
    two_d = tmp_path / "2d.csv"
    two_d.write_text("frame, timestamp, success, x_0, y_0\n1, 0.0, 1, 3, 4\n")
    with pytest.raises(PointFileError, match=r"2d.csv:1:1: not an OpenFace CSV with 3-D landmarks.*-3Dfp"):
        read_openface_csv(two_d)
    short = tmp_path / "short.csv"
    short.write_text(", ".join(header()) + "\n1, 0, 0.0\n")
    with pytest.raises(PointFileError, match=r"short.csv:2:\d+: 3 values for the header's"):
        read_openface_csv(short)


def test_a_track_drives_the_ict_face_through_its_68_landmarks(tmp_path):
    from rtedit.face import load_default_face
    from rtedit.face.rig import FaceRig
    face = load_default_face()
    points = read_openface_csv(write_csv(tmp_path / "take.csv", camera_landmarks(6)))
    rig = FaceRig.landmarks68()
    assert np.array_equal(rig.marker_vertices, face.landmarks_multipie68)
    mesh = rig.drive(points)  # frame 0, the neutral face, is the reference
    assert mesh.shape == (6, face.n_vertices, 3)
    assert np.abs(mesh[0] - face.vertices).max() < 1e-3
    truth = face.deform({"jawOpen": 1.0})
    lm = face.landmarks_multipie68
    assert np.abs(mesh[-1][lm] - truth[lm]).max() < 2e-3  # 4-decimal mm in the file
    lower = lm[[55, 56, 57, 58, 59, 65, 66, 67]]
    assert (mesh[-1][lower, 1] < face.vertices[lower, 1] - 1.0).all()  # the lower lip went down
