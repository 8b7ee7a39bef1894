"""Every numeric option of every subcommand against its valid range (issue 10).

Each option gets nan, inf, -inf, a negative, zero, a huge float and a huge
integer (plus a few values at its bounds). A valid value exits 0; an
invalid one exits 2 when parsing can tell (``argparse`` ``type=``) and 1
when only the data can (after loading), always with exactly one line on
stderr that names the option, and never a traceback. The expected codes
are written out here, independently of ``rtedit.cli.numbers.RANGES``; the
last tests check that table against the same bounds and against the README.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rtedit.cli import main
from rtedit.io import save
from rtedit.synth import generate

# The standard values, in the order of the expected-codes strings below.
VALUES = ("nan", "inf", "-inf", "-1", "0", "1e308", str(10 ** 30))
BIG = str(10 ** 30)


@pytest.fixture(scope="module", autouse=True)
def _one_blas_thread():
    """The clips' matrices are tiny: BLAS threads only cost time here (3x on a busy 2-core machine)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        yield
        return
    with threadpool_limits(1):
        yield


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    """Tiny built-in clips: walk (130 frames at 120 fps) and sneak, one gait cycle each."""
    folder = tmp_path_factory.mktemp("clips")
    paths = {}
    for style in ("walk", "sneak"):
        paths[style] = str(folder / f"{style}.bvh")
        save(generate(style, cycles=1), paths[style])
    return paths


def _cmd(template: str, value: str, clips, out: Path) -> list[str]:
    text = template.format(v=value, walk=clips["walk"], sneak=clips["sneak"], out=out)
    return text.split()


def _check(argv, expected: int, names, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    err = captured.err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    if expected == 0:
        assert code == 0, err
        assert "error" not in err, err
        return
    assert code == expected, f"exit {code} (expected {expected}) for {' '.join(argv)}: {err}"
    assert len(lines) == 1 and lines[0].startswith("rtedit: error: "), err
    for name in names:
        assert name in lines[0], f"{name!r} not named in {lines[0]!r}"


# (id, command with {v}, names the error line must hold, codes for VALUES, {other value: code})
CASES = [
    # decompose
    ("decompose -k", "decompose {walk} -k={v}", ["-k"], "2222221", {"1": 0, "3": 0}),
    ("decompose --variance", "decompose {walk} --variance={v}", ["--variance"], "2222222",
     {"1": 0, "0.9": 0, "1.0001": 2}),
    ("decompose --seed", "decompose {walk} -k 2 --seed={v}", ["--seed"], "2222022",
     {"4294967295": 0, "4294967296": 2}),
    # transfer
    ("transfer -k", "transfer {walk} {sneak} -k={v} -o {out}/t.bvh", ["-k"], "2222221", {"2": 0}),
    ("transfer --amount", "transfer {walk} {sneak} -k 3 --amount={v} -o {out}/t.bvh", ["--amount"], "2220022",
     {"10": 0, "-10": 0, "10.5": 2}),
    ("transfer --band", "transfer {walk} {sneak} -k 3 --band={v} -o {out}/t.bvh", ["--band"], "2222222",
     {"1": 0, "1000000": 0, "1000001": 2}),
    ("transfer --cutoff", "transfer {walk} {sneak} -k 3 --cutoff={v} -o {out}/t.bvh", ["--cutoff"], "2222211",
     {"59.9": 0, "60": 1}),
    ("transfer --component", "transfer {walk} {sneak} -k 3 --component={v} -o {out}/t.bvh", ["--component"],
     "2222221", {"1,3": 0, "4": 1, "1,4": 1}),
    ("transfer --range end", "transfer {walk} {sneak} -k 3 --range=0:{v} -o {out}/t.bvh", ["--range"], "2222221",
     {"130": 0, "131": 1}),
    ("transfer --range start", "transfer {walk} {sneak} -k 3 --range={v}:60 -o {out}/t.bvh", ["--range"],
     "2222022", {"59": 0, "60": 2}),
    ("transfer --style-range", "transfer {walk} {sneak} -k 3 --style-range=0:{v} -o {out}/t.bvh",
     ["--style-range"], "2222221", {"179": 0, "180": 1}),
    # edit
    ("edit -k", "edit {walk} -k={v} --scale 1:2 -o {out}/e.bvh", ["-k"], "2222221", {"2": 0}),
    ("edit --scale factor", "edit {walk} -k 3 --scale=1:{v} -o {out}/e.bvh", ["--scale"], "2220022",
     {"1000": 0, "-1000": 0, "1000.5": 2}),
    ("edit --scale component", "edit {walk} -k 3 --scale={v}:2 -o {out}/e.bvh", ["--scale"], "2222221",
     {"3": 0, "4": 1}),
    ("edit --zero", "edit {walk} -k 3 --zero={v} -o {out}/e.bvh", ["--zero"], "2222221", {"1": 0, "4": 1}),
    ("edit --translate", "edit {walk} -k 3 --translate=1:{v} -o {out}/e.bvh", ["--translate"], "2220022",
     {"1000": 0, "-1000.5": 2}),
    ("edit --translate component", "edit {walk} -k 3 --translate={v}:1 -o {out}/e.bvh", ["--translate"],
     "2222221", {"4": 1}),
    ("edit --replace target", "edit {walk} -k 3 --replace=1:0:20:{v} -o {out}/e.bvh", ["--replace"], "2222021",
     {"110": 0, "111": 1}),
    ("edit --replace source end", "edit {walk} -k 3 --replace=1:0:{v}:10 -o {out}/e.bvh", ["--replace"],
     "2222221", {"120": 0, "121": 1, "131": 1}),
    ("edit --replace source start", "edit {walk} -k 3 --replace=1:{v}:20:10 -o {out}/e.bvh", ["--replace"],
     "2222022", {"19": 0}),
    ("edit --replace component", "edit {walk} -k 3 --replace={v}:0:20:10 -o {out}/e.bvh", ["--replace"],
     "2222221", {"4": 1}),
    ("edit --range", "edit {walk} -k 3 --range=0:{v} --scale 1:2 -o {out}/e.bvh", ["--range"], "2222221",
     {"130": 0, "131": 1}),
    ("edit --fade", "edit {walk} -k 3 --range 20:80 --scale 1:2 --fade={v} -o {out}/e.bvh", ["--fade"], "2222022",
     {"3600": 0, "3601": 2}),
    ("edit --cutoff", "edit {walk} -k 3 --scale 1:2 --cutoff={v} -o {out}/e.bvh", ["--cutoff"], "2222211",
     {"59.9": 0, "60": 1, "1e-3": 0}),
    ("edit --seed", "edit {walk} -k 3 --seed={v} --zero 1 -o {out}/e.bvh", ["--seed"], "2222022", {}),
    # analyze
    ("analyze -k", "analyze {walk} -k={v}", ["-k"], "2222221", {"2": 0}),
    ("analyze --variance", "analyze {walk} --variance={v}", ["--variance"], "2222222", {"0.5": 0}),
    ("analyze --seed", "analyze {walk} -k 2 --seed={v}", ["--seed"], "2222022", {}),
    # demo
    ("demo --cycles", "demo --out {out}/d --cycles={v}", ["--cycles"], "2222222", {"1": 0, "101": 2}),
    ("demo --seed", "demo --out {out}/d --cycles 1 --seed={v}", ["--seed"], "2222022", {"7": 0}),
    ("demo --particles", "demo explosion --out {out}/d --particles={v}", ["--particles"], "2222222",
     {"1": 0, "1000001": 2}),
]

RENDER_CASES = [
    ("render --frame", "render {walk} -o {out}/r.png --size 64x64 --frame={v}", ["--frame"], "2222021",
     {"129": 0, "130": 1}),
    ("render --size width", "render {walk} -o {out}/r.png --size={v}x64", ["--size"], "2222222",
     {"16": 0, "8193": 2}),
    ("render --size height", "render {walk} -o {out}/r.png --size=64x{v}", ["--size"], "2222222", {"15": 2}),
    ("render --fps", "render {walk} -o {out}/r.png --size 64x64 --fps={v}", ["--fps"], "2222222",
     {"1": 0, "240": 0, "240.5": 2, "0.99": 2}),
    ("render --fps gif", "render {walk} -o {out}/r.gif --size 64x64 --fps={v}", ["--fps"], "2222222", {"4": 0}),
    ("render --camera yaw", "render {walk} -o {out}/r.png --size 64x64 --camera=side,yaw={v}",
     ["--camera", "yaw"], "2220022", {"360": 0, "-360": 0, "361": 2}),
    ("render --camera pitch", "render {walk} -o {out}/r.png --size 64x64 --camera=pitch={v}",
     ["--camera", "pitch"], "2220022", {"89": 0, "-89": 0, "90": 2, "-90": 2}),
    ("render --camera zoom", "render {walk} -o {out}/r.png --size 64x64 --camera=zoom={v}",
     ["--camera", "zoom"], "2222222", {"0.01": 0, "100": 0, "2": 0, "0.009": 2, "101": 2}),
    ("render -k", "render {walk} -o {out}/r.png --size 64x64 --components -k={v}", ["-k"], "2222221", {"2": 0}),
    ("render --seed", "render {walk} -o {out}/r.png --size 64x64 --seed={v}", ["--seed"], "2222022", {}),
]


def _params(cases):
    out = []
    for ident, template, names, codes, extra in cases:
        assert len(codes) == len(VALUES), ident
        for value, code in [*zip(VALUES, map(int, codes)), *extra.items()]:
            out.append(pytest.param(template, names, value, code, id=f"{ident}={value[:12]}"))
    return out


@pytest.mark.parametrize("template,names,value,code", _params(CASES))
def test_numeric_option(clips, tmp_path, capsys, template, names, value, code):
    _check(_cmd(template, value, clips, tmp_path), code, names, capsys)


@pytest.mark.parametrize("template,names,value,code", _params(RENDER_CASES))
def test_render_numeric_option(gl_ctx, clips, tmp_path, capsys, template, names, value, code):
    _check(_cmd(template, value, clips, tmp_path), code, names, capsys)


def test_analyze_representations_k_beyond_one_representation(clips, capsys):
    """-k that points allow but another representation of --representations does not: one line, exit 1."""
    from rtedit.decompose.fastica import principal_variances
    from rtedit.decompose.prepare import join
    from rtedit.io import load
    ranks = {}
    for rep in ("points", "quaternions", "euler", "expmap"):
        v = principal_variances(join([load(clips["walk"])], representation=rep).x)[1]
        ranks[rep] = int((v > 1e-12 * v[0]).sum())
    if min(ranks.values()) >= ranks["points"]:
        pytest.skip(f"no representation holds fewer directions than points ({ranks})")
    _check(["analyze", clips["walk"], "-k", str(ranks["points"]), "--representations"], 1, ["-k", "--representations"], capsys)


def test_negative_values_need_no_equals_sign_where_argparse_reads_them(clips, tmp_path, capsys):
    """``--amount -1`` (a plain negative) parses; ``--amount -inf`` is read as an option: still one line, exit 2."""
    _check(["transfer", clips["walk"], clips["sneak"], "-k", "3", "--amount", "-1", "-o", str(tmp_path / "t.bvh")],
           0, [], capsys)
    _check(["transfer", clips["walk"], clips["sneak"], "-k", "3", "--amount", "-inf", "-o", str(tmp_path / "u.bvh")],
           2, ["--amount"], capsys)


# The table itself -----------------------------------------------------------------------------------------------

BOUNDS = {  # name: (valid values, invalid values)
    "k": (["1", BIG], ["0", "1.5", "nan"]),
    "variance": (["1", "1e-9"], ["0", "1.01", "nan"]),
    "seed": (["0", "4294967295"], ["-1", "4294967296"]),
    "amount": (["-10", "10"], ["-10.01", "10.01", "inf"]),
    "band": (["1", "1000000"], ["0", "1000001"]),
    "cutoff": (["1e-9", "1e308"], ["0", "-1", "inf"]),
    "fade": (["0", "3600"], ["-0.1", "3600.1", "nan"]),
    "component": (["1", BIG], ["0", "-1", "1.0"]),
    "factor": (["-1000", "0", "1000"], ["1000.1", "-inf"]),
    "offset": (["-1000", "0", "1000"], ["-1000.1", "nan"]),
    "frame": (["0", BIG], ["-1", "nan"]),
    "fps": (["1", "240"], ["0.5", "241", "nan"]),
    "size": (["16", "8192"], ["15", "8193"]),
    "yaw": (["-360", "360"], ["-361", "inf"]),
    "pitch": (["-89", "89"], ["-90", "90"]),
    "zoom": (["0.01", "100"], ["0", "100.5", "nan"]),
    "cycles": (["1", "100"], ["0", "101"]),
    "particles": (["1", "1000000"], ["0", "1000001", "1.5", "nan"]),
    "loop": (["1", "1000"], ["0", "1001", "nan", "2.5"]),
}


def test_the_table_holds_these_bounds():
    import argparse

    from rtedit.cli.numbers import RANGES, number
    assert set(RANGES) == set(BOUNDS)
    for name, (good, bad) in BOUNDS.items():
        parse = number(name)
        for text in good:
            parse(text)
        for text in bad:
            with pytest.raises(argparse.ArgumentTypeError):
                parse(text)


def test_the_readme_lists_every_range():
    from rtedit.cli.numbers import RANGES
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme.split("### Numeric options", 1)[1].split("\n## ", 1)[0]
    for name, r in RANGES.items():
        for option in r.options:
            assert re.search(re.escape(option), section), (name, option)
