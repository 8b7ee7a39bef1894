"""Bad BVH input raises BVHParseError that says where, and nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rtedit.errors import BVHParseError
from rtedit.io.bvh_reader import parse_bvh, read_bvh

TINY = (Path(__file__).parent / "data" / "tiny.bvh").read_text()


def _error(text: str) -> BVHParseError:
    with pytest.raises(BVHParseError) as e:
        parse_bvh(text, "t.bvh")
    return e.value


def test_truncated_file():
    e = _error(TINY[: TINY.index("JOINT Leg")])
    assert e.line == 15 and "end of file" in e.message


def test_channel_count_larger_than_names():
    e = _error(TINY.replace("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 4 Zrotation Xrotation Yrotation"))
    assert (e.line, e.col) == (10, 3) and "expected a channel name" in e.message and "'End'" in e.message


def test_channel_count_not_a_number():
    e = _error(TINY.replace("CHANNELS 3 Zrotation", "CHANNELS three Zrotation"))
    assert (e.line, e.col) == (9, 12) and "whole number" in e.message


def test_unknown_channel_name():
    e = _error(TINY.replace("Xrotation Yrotation Zrotation", "Xrotation Yrotation Wrotation"))
    assert (e.line, e.col) == (18, 34) and "'Wrotation'" in e.message


def test_motion_line_too_few_numbers():
    e = _error(TINY.replace("1 2 3 90 0 0 0 0 0 90 0 0", "1 2 3 90 0 0 0 0 0 90 0"))
    assert (e.line, e.col) == (29, 24) and "11 numbers, expected 12" in e.message


def test_motion_line_too_many_numbers():
    e = _error(TINY.replace("1 2 3 90 0 0 0 0 0 90 0 0", "1 2 3 90 0 0 0 0 0 90 0 0 7"))
    assert (e.line, e.col) == (29, 27) and "13 numbers" in e.message


def test_one_short_one_long_line_with_equal_total():
    text = TINY.replace("0 0 0 0 0 0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0 0 0 0").replace(
        "1 2 3 90 0 0 0 0 0 90 0 0", "1 2 3 90 0 0 0 0 0 90 0 0 0")
    assert _error(text).line == 28


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1.2.3", "abc"])
def test_bad_numbers_in_motion(bad):
    e = _error(TINY.replace("1 2 3 90", f"1 2 {bad} 90"))
    assert (e.line, e.col) == (29, 5)


def test_nan_in_offset():
    e = _error(TINY.replace("OFFSET 0 2 0", "OFFSET 0 nan 0"))
    assert (e.line, e.col) == (8, 12) and "finite" in e.message


def test_empty_file():
    for text in ("", "   \n\n"):
        e = _error(text)
        assert e.line == 1 and "empty" in e.message


def test_binary_file(tmp_path):
    path = tmp_path / "b.bvh"
    path.write_bytes(b"HIERARCHY\nROOT \x00\x01\x02\xff")
    with pytest.raises(BVHParseError) as e:
        read_bvh(path)
    assert (e.value.line, e.value.col) == (2, 6) and "binary" in e.value.message
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(BVHParseError):
        read_bvh(path)
    path.write_bytes("HIERARCHY\n".encode() + b"\xc3\x28")
    with pytest.raises(BVHParseError, match="not UTF-8"):
        read_bvh(path)


def test_missing_motion_section():
    e = _error(TINY[: TINY.index("MOTION")])
    assert "missing 'MOTION'" in e.message


def test_frame_count_disagrees_with_data():
    e = _error(TINY.replace("Frames: 2", "Frames: 3"))
    assert "'Frames: 3' but the file has 2 motion lines" in e.message and e.line == 26
    e = _error(TINY.replace("Frames: 2", "Frames: 1"))
    assert "'Frames: 1' but the file has 2 motion lines" in e.message


@pytest.mark.parametrize("good,bad,line", [("JOINT Leg", "JIONT Leg", 15), ("OFFSET 1 0 0", "OFSET 1 0 0", 17),
                                           ("HIERARCHY", "HEIRARCHY", 1), ("Frames:", "Frame:", 26),
                                           ("End Site\n\t\t{\n\t\t\tOFFSET 0 -3", "End Sight\n\t\t{\n\t\t\tOFFSET 0 -3", 19)])
def test_misspelled_keyword(good, bad, line):
    e = _error(TINY.replace(good, bad))
    assert e.line == line and repr(bad.split()[0] if bad != "End Sight\n\t\t{\n\t\t\tOFFSET 0 -3" else "Sight") in e.message


def test_message_format_names_file_line_col(tmp_path):
    path = tmp_path / "bad.bvh"
    path.write_text(TINY.replace("JOINT Leg", "JIONT Leg"))
    with pytest.raises(BVHParseError) as e:
        read_bvh(path)
    assert str(e.value).startswith(f"{path}:15:2: expected 'JOINT', 'End Site' or '}}', found 'JIONT'")


def test_missing_file(tmp_path):
    with pytest.raises(BVHParseError, match="cannot read"):
        read_bvh(tmp_path / "none.bvh")


def _mutate(text: str, data) -> str:
    kind = data.draw(st.sampled_from(["delete", "insert", "replace", "truncate", "swap_lines"]))
    i = data.draw(st.integers(0, len(text)))
    if kind == "truncate":
        return text[:i]
    if kind == "delete":
        return text[:i] + text[i + data.draw(st.integers(1, 20)):]
    if kind == "insert":
        junk = data.draw(st.text(st.sampled_from(list("{} \t\n-.0123456789eE+naif#ROOTJINTEd\x00\r")), max_size=8))
        return text[:i] + junk + text[i:]
    if kind == "replace":
        token = data.draw(st.sampled_from(["{", "}", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "3", "6",
                                           "nan", "1e999", "-", "MOTION", "Frames:", "Zrotation", "x"]))
        return text[:i] + token + text[i + data.draw(st.integers(0, 6)):]
    lines = text.split("\n")
    a, b = data.draw(st.integers(0, len(lines) - 1)), data.draw(st.integers(0, len(lines) - 1))
    lines[a], lines[b] = lines[b], lines[a]
    return "\n".join(lines)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_mutated_files_only_raise_typed_errors(data):
    text = _mutate(TINY, data)
    try:
        parse_bvh(text, "m.bvh")
    except BVHParseError as e:
        assert e.line is not None and e.line >= 1 and e.col is not None and e.col >= 1
