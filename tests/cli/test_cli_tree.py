"""``kinfk tree`` (the drawing) and ``kinfk info`` (the summary), through ``main([...])`` and a subprocess.

Expected drawings and counts are written out here from the URDF files, not produced by kinfk.
"""

from __future__ import annotations

import itertools
import json
import re
import shlex
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.sax.saxutils import quoteattr

import pytest

from kinfk.cli import main
from kinfk.solver import kernel_description

from conftest import REPO, ROBOTS, run_cli

GRIPPER = str(ROBOTS / "gripper.urdf")
QUADRUPED = str(ROBOTS / "quadruped.urdf")
FLOATING = str(ROBOTS / "floating_base.urdf")
UR5 = str(ROBOTS / "ur5.urdf")
ROBOT_FILES = sorted(ROBOTS.glob("*.urdf"))
DEEP_LINKS = 3_000  # links after the root in the generated chain: deeper than Python's default recursion limit

EXAMPLE_LINE = r"^(?:\s+|examples?: )(kinfk {command} .*)$"  # an example command in --help (not the usage line)
TREE_PREFIX = re.compile(r"^(?:[│ ] {3})*(?:… \(depth \d+\) )?(?:├── |└── )")  # the drawing in front of a link name

GRIPPER_TREE = """\
gripper: 5 links, 2 degrees of freedom
mount
└── palm  ← wrist: revolute about +z, [-3.14159, 3.14159] rad
    ├── left_finger  ← left_finger_joint: prismatic along +y, [0, 0.04] m
    ├── right_finger  ← right_finger_joint: prismatic along +y, [-0.04, 0] m, mimics left_finger_joint (× -1 + 0)
    └── thumb  ← thumb_joint: prismatic along +x, [-0.02, 0.02] m, mimics right_finger_joint (× 0.5 + 0.01) = -0.5 × left_finger_joint + 0.01
"""

# gripper.urdf: right = -1 * left + 0; thumb = 0.5 * right + 0.01, folded onto the leader left_finger_joint
RIGHT_MULTIPLIER, RIGHT_OFFSET = -1.0, 0.0
THUMB_MULTIPLIER, THUMB_OFFSET = 0.5 * RIGHT_MULTIPLIER, 0.5 * RIGHT_OFFSET + 0.01

GRIPPER_INFO = """\
robot     gripper
file      robots/gripper.urdf
root      mount
links     5
joints    4: 1 revolute, 3 prismatic
dof       2: wrist, left_finger_joint
mimic     right_finger_joint = -1 × left_finger_joint + 0
mimic     thumb_joint = -0.5 × left_finger_joint + 0.01
tips      left_finger, right_finger, thumb
findings  1 warning (kinfk check robots/gripper.urdf lists them)
"""


def drawn_links(out: str) -> list[str]:
    """Link names of a tree drawing, in drawing order (the first line is the summary, the second the root)."""
    lines = out.splitlines()[1:]
    return [lines[0]] + [TREE_PREFIX.sub("", line).split("  ← ")[0] for line in lines[1:]]


def file_links(path: Path) -> list[str]:
    return [link.get("name", "") for link in ET.parse(path).getroot().iter("link")]


# --- help, exit codes ----------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["tree", "info"])
def test_help_exits_0_and_its_example_runs(
    command: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    examples = [m.group(1) for m in re.finditer(EXAMPLE_LINE.format(command=command), text, re.MULTILINE)]
    assert examples
    monkeypatch.chdir(REPO)  # the examples use paths relative to the repository
    for example in examples:
        assert main(shlex.split(example)[1:]) == 0, example


@pytest.mark.parametrize("command", ["tree", "info"])
def test_help_through_a_subprocess(command: str) -> None:
    result = run_cli(command, "--help")
    assert result.returncode == 0 and result.stderr == ""
    assert re.search(EXAMPLE_LINE.format(command=command) + "", result.stdout, re.MULTILINE), result.stdout


# --- tree ----------------------------------------------------------------------------------------
def test_gripper_drawing_exactly(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", GRIPPER]) == 0
    captured = capsys.readouterr()
    assert captured.out == GRIPPER_TREE and captured.err == ""


@pytest.mark.parametrize("path", ROBOT_FILES, ids=[p.name for p in ROBOT_FILES])
def test_every_link_is_drawn_once(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", str(path)]) == 0
    drawn = drawn_links(capsys.readouterr().out)
    assert sorted(drawn) == sorted(file_links(path)) and len(set(drawn)) == len(drawn)


def test_quadruped_legs_are_siblings_under_torso_in_file_order(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", QUADRUPED]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == "torso"
    top = [line for line in lines[2:] if line.startswith(("├── ", "└── "))]
    joints = ET.parse(QUADRUPED).getroot().iter("joint")
    hips_in_file_order = [j.find("child").get("link") for j in joints if j.find("parent").get("link") == "torso"]  # type: ignore[union-attr]
    assert hips_in_file_order == ["fl_hip", "fr_hip", "hl_hip", "hr_hip"]
    assert [line.split("  ← ")[0] for line in top] == [f"├── {hip}" for hip in hips_in_file_order[:-1]] + ["└── hr_hip"]
    # each leg's four links sit together under its hip, with the continuation bar for all but the last leg
    for k, hip in enumerate(hips_in_file_order):
        start = lines.index(next(line for line in top if f" {hip}  " in line))
        leg = lines[start + 1 : start + 4]
        bar = "    " if k == len(hips_in_file_order) - 1 else "│   "
        assert [line.split("  ← ")[0] for line in leg] == [
            f"{bar}└── {hip[:3]}thigh",
            f"{bar}    └── {hip[:3]}shank",
            f"{bar}        └── {hip[:3]}foot",
        ]


def deep_chain_urdf(n: int) -> str:
    links = [f'<link name="l{i}"/>' for i in range(n + 1)]
    joints = [
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/><origin xyz="0 0 0.01"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(n)
    ]
    return "\n".join(['<robot name="deep">', *links, *joints, "</robot>"]) + "\n"


def test_deep_chain_draws_without_recursion(tmp_path: Path) -> None:
    path = tmp_path / "deep.urdf"
    path.write_text(deep_chain_urdf(DEEP_LINKS))
    result = run_cli("tree", str(path))
    assert result.returncode == 0 and result.stderr == ""
    lines = result.stdout.splitlines()
    assert lines[0] == f"deep: {DEEP_LINKS + 1} links, {DEEP_LINKS} degrees of freedom"
    assert len(lines) == 1 + DEEP_LINKS + 1  # the summary, the root, one line per joint
    assert drawn_links(result.stdout) == [f"l{i}" for i in range(DEEP_LINKS + 1)]
    # Indentation stops at 32 levels (128 columns); deeper lines say their depth instead.
    assert lines[34] == " " * 4 * 32 + "└── l33  ← j32: revolute about +z, [-1, 1] rad"
    tip = f"… (depth {DEEP_LINKS}) └── l{DEEP_LINKS}  ← j{DEEP_LINKS - 1}: revolute about +z, [-1, 1] rad"
    assert lines[-1] == " " * 4 * 32 + tip
    assert max(map(len, lines)) < 250  # linear output: a 3,000-deep chain once printed 18 MB


# --- tree --dot ----------------------------------------------------------------------------------
def dot_tokens(text: str) -> list[tuple[str, str]]:
    """DOT's tokens as Graphviz's scanner (lib/cgraph/scan.l) reads them: ("q", quoted string's
    text, with \\" turned into a quote and a backslash pair kept whole) or ("p", punctuation/word)."""
    tokens, k = [], 0
    while k < len(text):
        c = text[k]
        if c.isspace():
            k += 1
        elif c == '"':
            out, k = [], k + 1
            while text[k] != '"':
                if text[k] == "\\" and text[k + 1] == '"':
                    out.append('"')
                    k += 2
                elif text[k] == "\\" and text[k + 1] == "\\":
                    out.append("\\\\")
                    k += 2
                elif text[k] == "\\" and text[k + 1] == "\n":
                    k += 2  # an escaped newline is dropped
                else:
                    out.append(text[k])
                    k += 1
            tokens.append(("q", "".join(out)))
            k += 1
        elif text.startswith("->", k):
            tokens.append(("p", "->"))
            k += 2
        elif c in "{}[];=,":
            tokens.append(("p", c))
            k += 1
        else:
            end = re.match(r"[A-Za-z0-9_.]+", text[k:])
            assert end, f"unexpected {text[k : k + 20]!r}"
            tokens.append(("p", end.group()))
            k += end.end()
    return tokens


def dot_graph(text: str) -> tuple[str, list[str], list[tuple[str, str, dict[str, str]]]]:
    """(graph name, node ids, edges (tail, head, attributes)) of ``kinfk tree --dot``'s statements."""
    tokens = dot_tokens(text)
    assert tokens[0] == ("p", "digraph") and tokens[1][0] == "q" and tokens[2] == ("p", "{") and tokens[-1] == ("p", "}")
    statements: list[list[tuple[str, str]]] = [[]]
    for token in tokens[3:-1]:
        if token == ("p", ";"):
            statements.append([])
        else:
            statements[-1].append(token)
    nodes, edges = [], []
    for st in statements[:-1]:
        if st[0] == ("p", "node"):
            continue
        if len(st) == 1:
            nodes.append(st[0][1])
            continue
        assert st[0][0] == "q" and st[1] == ("p", "->") and st[2][0] == "q" and st[3] == ("p", "[") and st[-1] == ("p", "]")
        attributes = [t for t in st[4:-1] if t != ("p", ",")]
        edges.append((st[0][1], st[2][1], {attributes[i][1]: attributes[i + 2][1] for i in range(0, len(attributes), 3)}))
    assert statements[-1] == []
    return tokens[1][1], nodes, edges


def drawn(escstring: str) -> str:
    """What Graphviz draws for a label: a backslash pair is one backslash, \\n a new line."""
    return re.sub(r"\\(.)", lambda m: "\n" if m.group(1) == "n" else m.group(1), escstring)


HOSTILE = ['a"b', "c\\", 'd\\"e', 'x" -> "evil" [label="x', "\\N", "new\nline", "<b>html</b>", "π"]


def hostile_urdf() -> str:
    """A chain whose every name is one of HOSTILE (XML-escaped: &#10; keeps the newline)."""

    def attr(name: str) -> str:
        return quoteattr(name, {"\n": "&#10;"})

    links = [f"<link name={attr(n)}/>" for n in HOSTILE]
    joints = [
        f'<joint name={attr("j " + n)} type="fixed"><parent link={attr(p)}/><child link={attr(c)}/></joint>'
        for n, p, c in zip(HOSTILE[1:], HOSTILE[:-1], HOSTILE[1:], strict=True)
    ]
    return "\n".join([f"<robot name={attr(HOSTILE[0])}>", *links, *joints, "</robot>"]) + "\n"


def test_dot_of_the_gripper(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", GRIPPER, "--dot"]) == 0
    name, nodes, edges = dot_graph(capsys.readouterr().out)
    assert name == "gripper" and nodes == ["mount", "palm", "left_finger", "right_finger", "thumb"]
    summary = {words: TREE_PREFIX.sub("", link) for link, words in (line.split("  ← ") for line in GRIPPER_TREE.splitlines()[2:])}
    labelled = {f"{drawn(a['label']).replace(chr(10), ': ', 1)}": head for _, head, a in edges}
    assert labelled == summary
    assert [(tail, head) for tail, head, _ in edges] == [("mount", "palm")] + [
        ("palm", f) for f in ("left_finger", "right_finger", "thumb")
    ]


def test_dot_names_cannot_break_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "hostile.urdf"
    path.write_text(hostile_urdf())
    assert main(["tree", str(path), "--dot"]) == 0
    name, nodes, edges = dot_graph(capsys.readouterr().out)
    assert drawn(name) == HOSTILE[0]
    assert [drawn(n) for n in nodes] == HOSTILE  # every name one node, drawn as written
    assert len(set(nodes)) == len(HOSTILE)
    assert [(drawn(t), drawn(h)) for t, h, _ in edges] == list(itertools.pairwise(HOSTILE))
    assert [drawn(a["label"]) for _, _, a in edges] == [f"j {n}\nfixed" for n in HOSTILE[1:]]
    assert all(a["style"] == "dashed" for _, _, a in edges)


def test_dot_through_a_subprocess() -> None:
    result = run_cli("tree", UR5, "--dot")
    assert result.returncode == 0 and result.stderr == ""
    name, nodes, edges = dot_graph(result.stdout)
    assert name == "ur5" and len(nodes) == 8 and len(edges) == 7


# --- info ----------------------------------------------------------------------------------------
def test_info_gripper_text_exactly(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)  # so that the file row is the relative path given
    assert main(["info", "robots/gripper.urdf"]) == 0
    captured = capsys.readouterr()
    assert captured.out == GRIPPER_INFO + f"kernel    {kernel_description()}\n" and captured.err == ""


def test_info_gripper_json_folds_the_mimic_of_a_mimic(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", GRIPPER, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["dof"] == 2 and info["joint_names"] == ["wrist", "left_finger_joint"]
    assert info["joints"] == {"revolute": 1, "prismatic": 3} and info["links"] == 5
    assert info["mimic"] == {
        "right_finger_joint": {"leader": "left_finger_joint", "multiplier": RIGHT_MULTIPLIER, "offset": RIGHT_OFFSET},
        "thumb_joint": {"leader": "left_finger_joint", "multiplier": THUMB_MULTIPLIER, "offset": THUMB_OFFSET},
    }
    assert info["floating"] == [] and info["tips"] == ["left_finger", "right_finger", "thumb"]


def test_info_floating_base_lists_the_floating_joint(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", FLOATING, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["floating"] == ["base_joint"] and info["root"] == "world"
    assert info["joints"] == {"revolute": 2, "floating": 1} and info["dof"] == 2
    assert "base_joint" not in info["joint_names"]
    assert main(["info", FLOATING]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert "floating  base_joint  (set with --floating NAME=x,y,z,roll,pitch,yaw, or fk(..., floating={name: T}))" in rows
    assert "joints    3: 2 revolute, 1 floating" in rows


def test_info_ur5_counts(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", UR5, "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["joints"] == {"revolute": 6, "fixed": 1} and info["links"] == 8 and info["dof"] == 6
    assert info["mimic"] == {} and info["floating"] == [] and info["tips"] == ["tool0"]
    assert main(["info", UR5]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert "links   8" in rows and "joints  7: 6 revolute, 1 fixed" in rows


def test_info_json_through_a_subprocess() -> None:
    result = run_cli("info", "robots/gripper.urdf", "--json")
    assert result.returncode == 0 and result.stderr == ""
    info = json.loads(result.stdout)
    assert info["file"] == "robots/gripper.urdf" and info["mimic"]["thumb_joint"]["multiplier"] == THUMB_MULTIPLIER
