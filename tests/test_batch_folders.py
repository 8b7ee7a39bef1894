"""Where a batch's clips are named from and where its outputs may go: an output folder apart from every input
folder, and clips from folders on different roots named from their own folder, never by an absolute path."""

from __future__ import annotations

import os

import pytest

from batch_runs import rtedit


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """Two synthetic clips under ``u/lib`` and a style clip beside ``u``."""
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.library import write_library
    root = tmp_path_factory.mktemp("batch_folders")
    write_library(root / "u" / "lib", 2, seed=1, cycles=1)
    write_bvh(generate("sneak", cycles=1), root / "sneak.bvh")
    return root


def _listing(folder) -> list:
    return sorted(str(p) for p in folder.rglob("*"))


@pytest.mark.parametrize("mode", ["transfer", "render"])
def test_an_output_folder_inside_the_library_is_refused_before_any_work(library, mode):
    lib = library / "u" / "lib"
    before = _listing(lib)
    style = ("--style", library / "sneak.bvh") if mode == "transfer" else ()
    out = lib / "walk" / "styled"
    proc = rtedit("batch", mode, lib, *style, "-o", out, check=False)
    assert proc.returncode == 1 and proc.stderr == (
        f"rtedit: error: {out}: the output folder is inside the input folder {lib}; its outputs would join the "
        "library (choose a folder outside it)\n"), proc.stderr
    assert _listing(lib) == before


def test_an_output_folder_equal_to_or_holding_an_input_is_refused(library):
    from rtedit.batch.clips import find_clips, output_paths
    from rtedit.errors import RteditError
    lib = library / "u" / "lib"
    clips = find_clips([lib])
    with pytest.raises(RteditError, match="^.*/u/lib: the output folder is inside the input folder .*/u/lib;"):
        output_paths(clips, lib)
    with pytest.raises(RteditError, match=r"^.*/u: the output folder holds the input .*/u/lib/walk/walk_0001\.bvh"):
        output_paths(clips, library / "u")
    one_file = find_clips([lib / "walk" / "walk_0001.bvh"])
    with pytest.raises(RteditError, match="the output folder holds the input"):
        output_paths(one_file, lib)
    assert output_paths(one_file, library / "out") == [library / "out" / "walk_0001.bvh"]
    beside = find_clips([f"{lib}/*/*.bvh"])  # a glob's fixed folder is an input folder too
    with pytest.raises(RteditError, match="is inside the input folder"):
        output_paths(beside, lib / "previews")


def test_clips_from_folders_on_different_roots_are_named_from_their_own_folders(library, mocap):
    from rtedit.batch.clips import find_clips, output_paths
    lib, cmu = library / "u" / "lib", mocap / "cmu"
    assert os.path.commonpath([lib, cmu]) == "/"
    clips = find_clips([lib, cmu])
    expected = sorted([f"lib/{p.relative_to(lib).as_posix()}" for p in lib.rglob("*.bvh")]
                      + [f"cmu/{p.name}" for p in cmu.glob("*.bvh")])
    assert [c.rel for c in clips] == expected
    out = library / "out"
    assert all(str(p).startswith(f"{out}/lib/") or str(p).startswith(f"{out}/cmu/")
               for p in output_paths(clips, out))
    # one folder, files of one folder or of several inside one: named from that folder as before
    assert [c.rel for c in find_clips([lib])] == ["walk/walk_0001.bvh", "walk/walk_0002.bvh"]
    assert [c.rel for c in find_clips([lib / "walk", lib])] == ["walk/walk_0001.bvh", "walk/walk_0002.bvh"]
    assert [c.rel for c in find_clips([lib / "walk" / "walk_0002.bvh", cmu / "35_01.bvh"])] == [
        "cmu/35_01.bvh", "walk/walk_0002.bvh"]


def test_a_batch_over_two_roots_writes_its_outputs_under_the_folders_names(library, mocap):
    lib, out = library / "u" / "lib", library / "previews"
    rtedit("batch", "render", lib, mocap / "cmu", "--include", "walk_0001.bvh", "--include", "35_01.bvh",
           "-o", out, "--size", "64x48", "--workers", "1")
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*.png")) == ["cmu/35_01.png",
                                                                                "lib/walk/walk_0001.png"]


def test_a_linked_clip_is_named_where_the_library_shows_it(library, tmp_path):
    from rtedit.batch.clips import find_clips, output_paths
    from rtedit.errors import RteditError
    lib = tmp_path / "linked"
    (lib / "walk").mkdir(parents=True)
    (lib / "walk" / "far.bvh").symlink_to(library / "sneak.bvh")  # a clip kept elsewhere
    (lib / "here").symlink_to(library / "u" / "lib" / "walk", target_is_directory=True)
    assert [c.rel for c in find_clips([lib])] == ["walk/far.bvh"]  # linked folders are not searched
    with pytest.raises(RteditError, match="is inside the input folder"):
        output_paths(find_clips([library / "u" / "lib"]), lib / "here" / "out")  # through the link, still inside


def test_a_ply_sequence_in_a_folder_is_one_clip(tmp_path):
    from rtedit.batch.clips import find_clips
    from rtedit.io.ply_files import write_ply_sequence
    from rtedit.synth.explosion import explosion
    lib = tmp_path / "lib"
    lib.mkdir()
    write_ply_sequence(explosion(50, frames=4), str(lib / "smoke.####.ply"))
    write_ply_sequence(explosion(50, frames=3, seed=1), str(lib / "dust.####.ply"))
    (lib / "walk.bvh").write_text("")
    assert [c.rel for c in find_clips([lib])] == ["dust.0001.ply", "smoke.0001.ply", "walk.bvh"]
