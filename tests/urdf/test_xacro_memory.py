"""A small xacro file cannot make kinfk build a big value (issue 22, class 5): memory is counted in
bytes and refused before it is spent; a ``<!DOCTYPE>`` is refused in every xacro source before it
is parsed; a glob include cannot name a file outside the robot's tree; the expansion takes a
deadline for a whole run.

Each attack runs in a real process capped at ``CAP_BYTES`` of address space and ``BOMB_TIMEOUT_S``,
its peak resident memory read inside it (``VmHWM``). Against the code before this file (kinfk 88f0528^),
every attack below either peaked at 0.4-3 GB, was killed by the cap, or ran until the timeout.
"""

from __future__ import annotations

import random
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from xml.dom import minidom

import pytest

import kinfk
from kinfk.cli import main
from kinfk.urdf.packages import PackageSearch
from kinfk.urdf.xacro.files import expand

from conftest import REPO, SEED, kinfk_with_peak, one_line, peak_mb

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
CAP_BYTES = 1536 * 1024 * 1024  # address space of the attacked process: the old code ran into it
PEAK_MB = 400  # generous: every attack ends far below, at the 256 MiB budget at most
BOMB_TIMEOUT_S = 120  # the old code ran past it on three attacks; the new one ends each in seconds
CLEF = "\U0001d11e"  # a character of four bytes in UTF-8 and in memory
SECRET = "SECRET-CANARY-4d1b"


def robot(body: str) -> str:
    return f'<robot name="r" {NS}>{body}</robot>'


def doubling(char: str, levels: int = 30) -> str:
    """Properties each twice the one before: 2**30 characters from a 1.6 kB file."""
    first = f'<xacro:property name="p0" value="{char}"/>'
    rest = "".join(f'<xacro:property name="p{i}" value="${{p{i - 1}}}${{p{i - 1}}}"/>' for i in range(1, levels + 1))
    return robot(first + rest + f'<link name="${{p{levels}}}"/>')


def macro_tree(levels: int, leaf: str) -> str:
    """A macro calling the next twice, ``levels`` deep: 2**levels copies of ``leaf``."""
    calls = "".join(f'<xacro:macro name="m{i}"><xacro:m{i + 1}/><xacro:m{i + 1}/></xacro:macro>' for i in range(levels))
    return calls + f'<xacro:macro name="m{levels}">{leaf}</xacro:macro><xacro:m0/>'


def block_doubling(levels: int = 24) -> str:
    """Each macro inserts its block twice into the next one's block: 2**24 copies of an element
    of 200 attributes, cloned by ``insert_block`` (no macro call copies them)."""
    calls = "".join(
        f'<xacro:macro name="b{i}" params="*x"><xacro:b{i + 1}><g><xacro:insert_block name="x"/>'
        f'<xacro:insert_block name="x"/></g></xacro:b{i + 1}></xacro:macro>'
        for i in range(levels)
    )
    element = "<a " + " ".join(f'a{i}=""' for i in range(200)) + "/>"
    return robot(calls + f'<xacro:macro name="b{levels}" params="*x"><xacro:insert_block name="x"/></xacro:macro>'
                 f"<xacro:b0>{element}</xacro:b0>")  # fmt: skip


def entity_bomb(refs: int) -> str:
    """A DTD whose entity expat expands in an attribute: 280 characters for each 3 bytes."""
    dtd = f'<!DOCTYPE robot SYSTEM "file:///etc/passwd" [\n<!ENTITY a "{"x" * 280}">\n]>\n'
    return '<?xml version="1.0"?>\n' + dtd + robot('<link name="l"/><a b="' + "&a;" * refs + '"/>')


BIG = '<xacro:property name="big" value="${\'x\' * 10**6}"/>'
ATTACKS: dict[str, dict[str, str]] = {
    # name: the files, robot.urdf.xacro first; what the old code did (peak RSS, time): docs/performance.md
    "doubling-4-byte": {"robot.urdf.xacro": doubling(CLEF)},
    "doubling-3-byte": {"robot.urdf.xacro": doubling("\u20ac")},
    "join-of-many": {"robot.urdf.xacro": robot(BIG + '<link name="' + "${big}" * 2000 + '"/>')},
    "f-string-join": {
        "robot.urdf.xacro": robot(
            '<xacro:arg name="a" default="${\'x\' * 500000}"/>' + "<link name=\"$(eval f'" + "{a}" * 2000 + "')\"/>"
        )
    },
    "str-of-big-ints": {"robot.urdf.xacro": robot('<link name="${len(str([2**4999] * 499000))}"/>')},
    "fatal-join": {"robot.urdf.xacro": robot(BIG + '<link name="${xacro.fatal(' + "big," * 2000 + 'big)}"/>')},  # killed
    "substitution-replace": {  # xacro replaces each $(arg a) with the argument, once for each $( of the text
        "robot.urdf.xacro": robot(
            '<xacro:arg name="a" default="${\'x\' * 100000}"/>'
            "<xacro:property name=\"cmds\" value=\"${('arg a) $' + '(') * 20000}arg a\"/>"
            '<link name="$(${cmds})"/>'
        )
    },  # then the timeout
    "shared-value-urdf": {  # 256 links share one 4 MB name: a 1 GB URDF from 0.7 kB
        "robot.urdf.xacro": robot(
            f'<xacro:property name="big" value="${{\'{CLEF}\' * 10**6}}"/>' + macro_tree(8, '<link name="${big}"/>')
        )
    },
    "comment-copies": {  # 8,100 copies of a 40 kB comment: a 324 MB URDF from 42 kB
        "robot.urdf.xacro": robot(
            f'<xacro:macro name="m2"><!--{CLEF * 10000}--><g/></xacro:macro>'
            '<xacro:macro name="m1">' + "<xacro:m2/>" * 90 + "</xacro:macro>"
            '<xacro:macro name="m0">' + "<xacro:m1/>" * 90 + "</xacro:macro><xacro:m0/>"
        )
    },
    "block-copies": {"robot.urdf.xacro": block_doubling()},  # until the deadline stopped it
    "yaml-objects": {  # a 4 MB yaml file loaded 64 times: 300 bytes of objects for each of its bytes
        "robot.urdf.xacro": robot(macro_tree(6, "<link name=\"${len(xacro.load_yaml('table.yaml'))}\"/>")),
        "table.yaml": "[" + "0," * 2_000_000 + "0]\n",
    },  # then the timeout (PyYAML never looked at the deadline)
    "doctype-entities": {"robot.urdf.xacro": entity_bomb(4_000_000)},  # 12 MB: expat out of memory
}


@dataclass(frozen=True)
class Run:
    returncode: int | None  # None: killed at the timeout
    stdout: str
    stderr: str
    peak_mb: float


def run_capped(args: list[str], folder: Path) -> Run:
    """``python -m kinfk ARGS`` with its address space capped, its peak resident memory measured
    inside it (conftest.PEAK_LAUNCHER: os.wait4's would start from this pytest process's)."""
    out, err, report = folder / "stdout", folder / "stderr", folder / "peak_kb"
    with out.open("wb") as stdout, err.open("wb") as stderr:
        proc = subprocess.Popen(kinfk_with_peak(args, report, CAP_BYTES), stdout=stdout, stderr=stderr, cwd=REPO)
    try:
        code: int | None = proc.wait(timeout=BOMB_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        code = None
    return Run(code, out.read_text(errors="replace"), err.read_text(errors="replace"), peak_mb(report))


def plant(folder: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    return folder / next(iter(files))


# --- memory ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(ATTACKS))
def test_attack_is_refused_in_one_line_with_little_memory(name: str, tmp_path: Path) -> None:
    path = plant(tmp_path, ATTACKS[name])
    run = run_capped(["tree", str(path)], tmp_path)
    assert run.returncode == 1, (run.returncode, run.stderr[-500:])
    assert one_line(run.stderr) and run.stdout == "", run.stderr[-500:]
    assert "kinfk refused to expand it: " in run.stderr or "<!DOCTYPE> is not allowed" in run.stderr, run.stderr
    assert run.peak_mb < PEAK_MB, f"{name}: peak {run.peak_mb:.0f} MB"


def test_check_reports_the_attack_as_a_finding(tmp_path: Path) -> None:
    path = plant(tmp_path, ATTACKS["shared-value-urdf"])
    run = run_capped(["check", str(path)], tmp_path)
    assert run.returncode == 1 and "xacro-error" in run.stdout and "bytes of text" in run.stdout, run.stdout + run.stderr
    assert run.peak_mb < PEAK_MB


TEXT_SOURCES = (
    '<xacro:property name="nel" value="${\'\\x85\' * 600000}"/>'  # U+0085 is not printable: repr makes 4 of each
    '<xacro:property name="ints" value="${[2**4999] * 600}"/>'  # 900,000 characters as text: within the bound
    '<xacro:arg name="a" default="${\'x\' * 600000}"/>'
)


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ("${python.repr(nel)}", "repr() of more than"),
        ("${python.list(python.map(python.str, python.range(10**6)))}", "collection of more than"),
        ("${python.sorted(python.range(10**6))}", "collection of more than"),
        ("${'%(k)s%(k)s' % python.dict(k=ints)}", "'%' format of more than"),
        ("$(eval f'{a}{a}')", "text of more than"),
        ("${ints}${ints}", "text of more than"),
        ("${python.str([ints, ints])}", "items or characters"),
    ],
)
def test_text_is_bounded_before_it_is_made(value: str, why: str, tmp_path: Path) -> None:
    """str(), repr(), formats, joins and collections of iterators are refused before they are made."""
    path = plant(tmp_path, {"robot.urdf.xacro": robot(f'{TEXT_SOURCES}<link name="{value}"/>')})
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    message = str(info.value)
    assert "refused" in message and why in message, message
    assert "\n" not in message and len(message) < 2000


def test_a_real_robot_expands_as_xacro_expands_it(monkeypatch: pytest.MonkeyPatch) -> None:
    """The accounting changes no output: the test robot's sandboxed expansion is byte for byte what
    xacro itself makes of it (its own parse, eval_text and replace_node, no kinfk in the way)."""
    import xacro
    from xacro import substitution_args

    package = REPO / "tests" / "xacro" / "kinfk_arm_description"
    arm = package / "urdf" / "arm.urdf.xacro"
    monkeypatch.setattr(substitution_args, "_eval_find", lambda name: str(package))
    expected = xacro.process_file(str(arm)).toprettyxml(indent="  ")
    assert expand(arm, search=PackageSearch({"kinfk_arm_description": str(package)})).decode("utf-8") == expected


def test_non_ascii_text_expands_as_utf8(tmp_path: Path) -> None:
    path = plant(tmp_path, {"robot.urdf.xacro": robot(f'<link name="l{CLEF}€"/><!-- {CLEF} -->')})
    text = expand(path).decode("utf-8")
    assert f'<link name="l{CLEF}€"/>' in text


# --- DOCTYPE --------------------------------------------------------------------------------------
DOCTYPE = '<?xml version="1.0"?>\n<!-- a comment -->\n<!DOCTYPE robot SYSTEM "file:///etc/passwd" [<!ENTITY e "x">]>\n'


@pytest.fixture
def doctype_files(tmp_path: Path) -> dict[str, Path]:
    top = plant(tmp_path, {"top.urdf.xacro": DOCTYPE + robot('<link name="a&e;"/>')})
    plant(tmp_path, {"part.xacro": DOCTYPE + robot('<link name="b&e;"/>')})
    included = plant(tmp_path, {"includes.urdf.xacro": robot('<link name="a"/>\n<xacro:include filename="part.xacro"/>')})
    return {"top": top, "included": included}


@pytest.mark.parametrize("where", ["top", "included"])
def test_doctype_is_refused_by_load(where: str, doctype_files: dict[str, Path]) -> None:
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(doctype_files[where])
    (found,) = info.value.findings
    assert found.code == "xml-doctype" and found.location.line == 3
    assert Path(found.location.file).name == ("top.urdf.xacro" if where == "top" else "part.xacro")


@pytest.mark.parametrize("where", ["top", "included"])
def test_doctype_is_refused_even_for_a_trusted_file(where: str, doctype_files: dict[str, Path]) -> None:
    with pytest.raises(kinfk.URDFSyntaxError, match="not allowed in a xacro file") as info:
        kinfk.load(doctype_files[where], trust_xacro=True)
    assert info.value.findings[0].location.line == 3


@pytest.mark.parametrize("where", ["top", "included"])
def test_doctype_is_refused_by_check(where: str, doctype_files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(doctype_files[where])]) == 1
    out = capsys.readouterr().out
    name = "top.urdf.xacro" if where == "top" else "part.xacro"
    assert f"{name}:3: error xml-doctype" in out and "passwd" not in out


@pytest.mark.parametrize("where", ["top", "included"])
def test_doctype_expand_writes_nothing(where: str, doctype_files: dict[str, Path], tmp_path: Path) -> None:
    out = tmp_path / "out.urdf"
    run = subprocess.run(
        [sys.executable, "-m", "kinfk", "expand", str(doctype_files[where]), "-o", str(out)],
        capture_output=True, text=True, cwd=REPO, timeout=BOMB_TIMEOUT_S,
    )  # fmt: skip
    assert run.returncode == 1 and one_line(run.stderr) and "<!DOCTYPE> is not allowed" in run.stderr, run.stderr
    assert not out.exists() and run.stdout == ""
    to_stdout = subprocess.run(
        [sys.executable, "-m", "kinfk", "expand", str(doctype_files[where])],
        capture_output=True, text=True, cwd=REPO, timeout=BOMB_TIMEOUT_S,
    )  # fmt: skip
    assert to_stdout.returncode == 1 and to_stdout.stdout == "" and "passwd" not in to_stdout.stderr


@pytest.mark.parametrize(
    ("prolog", "line"),
    [
        ("<!DOCTYPE robot>\n", 1),
        ("\ufeff<!DOCTYPE robot>\n", 1),
        ('<?xml version="1.0"?><?pi x="y"?>\n\n<!DOCTYPE robot>', 3),
        ("<!-- <robot/> -->\n<!DOCTYPE robot [<!ENTITY e SYSTEM 'file:///etc/passwd'>]>", 2),
    ],
)
def test_doctype_after_any_prolog_is_refused_in_the_xacro_file(prolog: str, line: int, tmp_path: Path) -> None:
    """Refused where it is written, before expansion (not later, in the expanded URDF)."""
    path = plant(tmp_path, {"robot.urdf.xacro": prolog + robot('<link name="a"/>')})
    for trust in (False, True):
        with pytest.raises(kinfk.URDFSyntaxError) as info:
            kinfk.load(path, trust_xacro=trust)
        (found,) = info.value.findings
        assert (found.code, found.location.file, found.location.line) == ("xml-doctype", str(path), line)


def test_doctype_in_an_encoding_the_scan_cannot_read_is_refused_by_the_parser(tmp_path: Path) -> None:
    """From stdin (bytes, any encoding expat reads): a UTF-16 DOCTYPE stops the parser at once."""
    data = ('<?xml version="1.0" encoding="UTF-16"?>\n<!DOCTYPE robot>\n' + robot('<link name="a"/>')).encode("utf-16")
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        expand(tmp_path / "stdin.xacro", data=data)
    assert info.value.findings[0].code == "xml-doctype" and info.value.findings[0].location.line == 2


def test_doctype_named_only_in_a_comment_is_no_doctype(tmp_path: Path) -> None:
    path = plant(tmp_path, {"robot.urdf.xacro": "<!-- no <!DOCTYPE> here -->\n" + robot('<link name="a"/><!-- <!DOCTYPE x> -->')})
    assert kinfk.load(path).link_names == ("a",)


# --- include globs ----------------------------------------------------------------------------------
@pytest.mark.parametrize("secret_exists", [True, False])
def test_glob_cannot_name_a_file_outside(secret_exists: bool, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``sub/*/../../../s?cret.t?t`` names a file above the robot's folder; whether it exists makes
    no difference to what kinfk says."""
    if secret_exists:
        (tmp_path / "secret.txt").write_text(robot(f'<link name="{SECRET}"/>'))
    folder = tmp_path / "robot"
    (folder / "sub" / "a").mkdir(parents=True)
    path = plant(folder, {"robot.urdf.xacro": robot('<xacro:include filename="sub/*/../../../s?cret.t?t"/><link name="a"/>')})
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    message = str(info.value)
    assert "'..' after a wildcard" in message and SECRET not in message and "secret.txt" not in message
    assert main(["check", str(path)]) == 1
    captured = capsys.readouterr()
    assert SECRET not in captured.out + captured.err and "'..' after a wildcard" in captured.out


@pytest.mark.parametrize("secret_exists", [True, False])
def test_glob_match_through_a_symlink_out_is_dropped(secret_exists: bool, tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    if secret_exists:
        (outside / "part.xacro").write_text(robot(f'<link name="{SECRET}"/>'))
    folder = tmp_path / "robot"
    (folder / "parts").mkdir(parents=True)
    (folder / "parts" / "link").symlink_to(outside)
    (folder / "parts" / "inside").mkdir()
    (folder / "parts" / "inside" / "part.xacro").write_text(robot('<link name="b"/>'))
    body = '<xacro:include filename="parts/*/part.xacro"/><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
    path = plant(folder, {"robot.urdf.xacro": robot(body)})
    assert set(kinfk.load(path).link_names) == {"a", "b"}  # the same robot, whether the file outside exists or not


def test_glob_inside_the_tree_still_includes_every_match(tmp_path: Path) -> None:
    (tmp_path / "parts").mkdir()
    for name in ("b", "c"):
        (tmp_path / "parts" / f"{name}.xacro").write_text(robot(f'<link name="{name}"/>'))
    joints = "".join(f'<joint name="j{c}" type="fixed"><parent link="a"/><child link="{c}"/></joint>' for c in "bc")
    path = plant(tmp_path, {"robot.urdf.xacro": robot(f'<xacro:include filename="parts/*.xacro"/><link name="a"/>{joints}')})
    assert set(kinfk.load(path).link_names) == {"a", "b", "c"}


# --- the run's deadline -----------------------------------------------------------------------------
def test_a_deadline_replaces_the_per_file_limit(tmp_path: Path) -> None:
    path = plant(tmp_path, {"robot.urdf.xacro": robot('<link name="${1 + 1}"/>')})
    assert b'<link name="2"/>' in expand(path, deadline=time.monotonic() + 60)
    with pytest.raises(kinfk.URDFSyntaxError, match="the run's time budget ran out"):
        expand(path, deadline=time.monotonic() - 1)
    with pytest.raises(kinfk.URDFSyntaxError, match="the run's time budget ran out"):
        kinfk.urdf.read_robot_file(path, deadline=time.monotonic() - 1)


def test_a_long_expansion_stops_at_the_given_deadline(tmp_path: Path) -> None:
    """An include of 200,000 sibling elements takes seconds; a deadline a fraction of a second
    away ends it."""
    (tmp_path / "many.xacro").write_text(robot("<c/>" * 200_000))
    path = plant(tmp_path, {"robot.urdf.xacro": robot('<xacro:include filename="many.xacro"/>')})
    start = time.monotonic()
    with pytest.raises(kinfk.URDFSyntaxError, match="time budget ran out"):
        expand(path, deadline=start + 0.2)
    assert time.monotonic() - start < BOMB_TIMEOUT_S


def test_an_include_of_200000_siblings_is_linear(tmp_path: Path) -> None:
    """xacro moves an included file's nodes one insertBefore at a time, each a scan of the
    siblings, quadratic in their number (the old times: docs/performance.md). The sandbox splices
    them in one slice."""
    (tmp_path / "many.xacro").write_text(robot('<link name="x"/>' + "<c/>" * 200_000))
    path = plant(tmp_path, {"robot.urdf.xacro": robot('<xacro:include filename="many.xacro"/>')})
    run = run_capped(["tree", str(path)], tmp_path)  # killed at BOMB_TIMEOUT_S
    assert run.returncode == 0 and run.stdout.startswith("r: 1 link"), run.stderr[-300:]


def _random_tree(rng: random.Random, doc: minidom.Document, depth: int = 0) -> minidom.Element:
    element = doc.createElement(f"e{depth}")
    for _ in range(rng.randrange(4)):
        kind = rng.randrange(4)
        if kind == 0 and depth < 3:
            element.appendChild(_random_tree(rng, doc, depth + 1))
        elif kind == 1:
            element.appendChild(doc.createTextNode(rng.choice(["a", " ", "b\n"])))
        elif kind == 2:
            element.appendChild(doc.createComment("c"))
        else:
            element.appendChild(doc.createElement("leaf"))
    return element


def _links(node: minidom.Node) -> list[tuple[str, str, str, str]]:
    """Every node's parent and siblings, by their place in the document, to compare two trees."""
    order: dict[int, str] = {}
    nodes = [node]
    for n in nodes:
        order[id(n)] = str(len(order))
        nodes += n.childNodes
    name = lambda n: "-" if n is None else order.get(id(n), "?")  # noqa: E731
    return [(name(n), name(n.parentNode), name(n.previousSibling), name(n.nextSibling)) for n in nodes[1:]]


@pytest.mark.parametrize("content_only", [True, False])
def test_the_splice_leaves_what_minidom_insert_before_leaves(content_only: bool) -> None:
    from kinfk.urdf.xacro.budget import Budget
    from kinfk.urdf.xacro.document import replacer

    rng = random.Random(SEED)
    for _ in range(300):
        state = rng.getstate()
        results = []
        for way in ("minidom", "splice"):  # the same random document twice
            rng.setstate(state)
            doc = minidom.Document()
            root = _random_tree(rng, doc)
            doc.appendChild(root)
            target = doc.createElement("target")
            if root.firstChild is not None and rng.random() < 0.5:
                root.insertBefore(target, root.firstChild)
            else:
                root.appendChild(target)
            by = [_random_tree(rng, doc) for _ in range(rng.randrange(3))]
            if way == "minidom":  # what xacro's replace_node does
                for item in by:
                    for child in list(item.childNodes) if content_only else [item]:
                        root.insertBefore(child, target)
                root.removeChild(target)
            else:
                replacer(Budget(1 << 30))(target, by, content_only)
            results.append((root.toxml(), _links(root), [item.toxml() for item in by], [_links(item) for item in by]))
        assert results[0] == results[1]
