"""A ``<mimic joint="X">`` whose leader X does not exist is read as urdfdom reads it.

urdfdom never looks a mimic's leader up: ``check_urdf`` prints the tree, and pinocchio's
``buildModelFromXML(text)`` (mimic off, its default) makes the joint an ordinary one; only
``mimic=True`` refuses the file ("The parent joint of the mimic joint is not in the kinematic
tree"). kinfk loads such a joint as an independent joint with a non-blocking ``mimic-undefined``
error, and a joint that mimics it follows it. The oracle for the poses is pinocchio without mimic,
whose q gets each follower's value written out (multiplier x leader + offset). example-robot-data's
alex_psyonic_hands has eight such fingers, four on each hand (they mimic 'index_q1', the joints are
'Left_index_q1' and 'Right_index_q1').
"""

from __future__ import annotations

import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import kinfk
from kinfk.check import check_file
from kinfk.cli import main

from conftest import CHECK_URDF_3, ORACLE_TOL, SEED, erd_share, pinocchio_q

# f mimics a joint that does not exist; g mimics f, h mimics g (a chain whose root leader is missing).
CHAIN = """<robot name="undefined_leader">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="i" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0.1 0 0.2" rpy="0 0.3 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="f" type="continuous">
    <parent link="b"/><child link="c"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 1 0"/>
    <mimic joint="nowhere" multiplier="3" offset="1"/>
  </joint>
  <joint name="g" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0 0.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="f" multiplier="-2" offset="0.25"/>
  </joint>
  <joint name="h" type="prismatic">
    <parent link="d"/><child link="e"/><origin xyz="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="g" multiplier="0.5" offset="0.1"/>
  </joint>
</robot>
"""
# Followers of undefined-leader joints across branches: k (written before f) follows f, p follows k
# (a follower of a follower, in another branch), g follows f and h follows g; m mimics another
# undefined joint and n follows m. Independent as urdfdom reads them: i, f, m.
TREE = """<robot name="undefined_leader_tree">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <link name="s"/><link name="t"/><link name="u"/><link name="v"/>
  <joint name="k" type="revolute">
    <parent link="a"/><child link="s"/><origin xyz="0 -0.3 0.1" rpy="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="f" multiplier="0.5" offset="-0.2"/>
  </joint>
  <joint name="i" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0.1 0 0.2" rpy="0 0.3 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="f" type="prismatic">
    <parent link="b"/><child link="c"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
    <mimic joint="nowhere" multiplier="3" offset="1"/>
  </joint>
  <joint name="g" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0 0.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="f" multiplier="2"/>
  </joint>
  <joint name="h" type="continuous">
    <parent link="d"/><child link="e"/><origin xyz="0 0 0.4" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/>
    <mimic joint="g" multiplier="-1.5" offset="0.3"/>
  </joint>
  <joint name="m" type="revolute">
    <parent link="s"/><child link="t"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="also_nowhere"/>
  </joint>
  <joint name="n" type="prismatic">
    <parent link="t"/><child link="u"/><origin xyz="0 0.1 0" rpy="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-4" upper="4" effort="1" velocity="1"/>
    <mimic joint="m" multiplier="4"/>
  </joint>
  <joint name="p" type="revolute">
    <parent link="u"/><child link="v"/><origin xyz="0 0 0.15"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="k" multiplier="3" offset="0.1"/>
  </joint>
</robot>
"""
# Each follower as kinfk folds it, derived by hand: value = multiplier x leader + offset, composed.
TREE_FOLDS = {
    "k": ("f", 0.5, -0.2),
    "g": ("f", 2.0, 0.0),
    "h": ("f", -3.0, 0.3),  # -1.5 * (2 f) + 0.3
    "n": ("m", 4.0, 0.0),
    "p": ("f", 1.5, -0.5),  # 3 * (0.5 f - 0.2) + 0.1
}
MIMIC_LINE = next(n for n, line in enumerate(CHAIN.splitlines(), 1) if 'joint="nowhere"' in line)
ALEX = "alex_description/urdf/alex_psyonic_hands.urdf"
FINGERS = [f"{side}_{finger}_q2" for side in ("Left", "Right") for finger in ("index", "middle", "ring", "pinky")]


@pytest.fixture
def tree(tmp_path: pathlib.Path) -> pathlib.Path:
    path = tmp_path / "tree.urdf"
    path.write_text(TREE)
    return path


@pytest.fixture
def chain(tmp_path: pathlib.Path) -> pathlib.Path:
    path = tmp_path / "chain.urdf"
    path.write_text(CHAIN)
    return path


def _pinocchio_without_mimic(text: str, names: tuple[str, ...], links: tuple[str, ...], qs: np.ndarray) -> list[dict]:
    """pinocchio's T_root_link at each row of ``qs``, values of ``names`` (every joint of the file
    pinocchio takes as independent, followers included), the text read with mimic off."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text)
    data = model.createData()
    poses = []
    for q in qs:
        pin.framesForwardKinematics(model, data, pinocchio_q(pin, model, dict(zip(names, q, strict=True))))
        poses.append({link: data.oMf[model.getFrameId(link, pin.BODY)].homogeneous.copy() for link in links})
    return poses


def _with_followers(robot: kinfk.Robot, qs: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
    """Every 1-DoF joint's value at each row of ``qs`` (kinfk's q): the followers' written out."""
    names = list(robot.joint_names)
    columns = [qs[:, k] for k in range(len(names))]
    for follower, mimic in robot.model.mimic_of.items():
        names.append(follower)
        columns.append(mimic.multiplier * qs[:, robot.joint_names.index(mimic.joint)] + mimic.offset)
    return tuple(names), np.stack(columns, axis=1)


def _configurations(robot: kinfk.Robot, seed: int, n: int = 5) -> np.ndarray:
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))


def test_the_joint_loads_as_an_independent_one_with_a_non_blocking_error(chain: pathlib.Path) -> None:
    robot = kinfk.load(chain)
    assert robot.joint_names == ("i", "f")  # f has a value of its own; g and h follow it
    assert {name: (m.joint, m.multiplier, m.offset) for name, m in robot.model.mimic_of.items()} == {
        "g": ("f", -2.0, 0.25),
        "h": ("f", -1.0, 0.225),  # 0.5 * (-2 f + 0.25) + 0.1
    }
    (found,) = [f for f in robot.findings if f.code == "mimic-undefined"]
    assert (found.severity, found.blocking) == ("error", False)
    assert found.location == kinfk.Location(str(chain), MIMIC_LINE, "joint 'f'")
    assert "mimics joint 'nowhere', which is not defined; it is read as an independent joint" in str(found)
    # g and h are fine mimics of their own: nothing else is an error
    assert [f.code for f in robot.findings if f.severity == "error"] == ["mimic-undefined"]


def test_strict_loading_and_check_still_report_it(chain: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(kinfk.InvalidRobotError, match="mimic"):
        kinfk.load(chain, strict=True)
    assert [(f.code, f.blocking) for f in check_file(chain) if f.severity == "error"] == [("mimic-undefined", False)]
    assert main(["check", str(chain)]) == 1  # an error all the same: the file is broken
    out = capsys.readouterr().out
    assert f"{chain}:{MIMIC_LINE}: error mimic-undefined joint 'f':" in out
    assert main(["pose", str(chain), "-q", "i=0.5", "-q", "f=0.25"]) == 0  # and it poses


def test_poses_equal_pinocchio_without_mimic(chain: pathlib.Path) -> None:
    robot = kinfk.load(chain)
    qs = _configurations(robot, SEED)
    names, full = _with_followers(robot, qs)
    expected = _pinocchio_without_mimic(CHAIN, names, robot.link_names, full)
    batch = robot.fk(qs)
    for k in range(len(qs)):
        for link in robot.link_names:
            np.testing.assert_allclose(batch[link][k], expected[k][link], rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_urdfdom_reads_it_and_pinocchio_refuses_it_only_with_mimic() -> None:
    """The rule's rationale, measured: urdfdom 6 (pinocchio) loads it as an ordinary joint, and
    refuses it only when asked to build mimics; urdfdom 3 (check_urdf) reads it."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(CHAIN)
    assert [model.names[j] for j in range(1, model.njoints)] == ["i", "f", "g", "h"]
    with pytest.raises(ValueError, match="mimic"):
        pin.buildModelFromXML(CHAIN, mimic=True)
    check_urdf = shutil.which(CHECK_URDF_3)
    if check_urdf is None:
        pytest.skip("Debian's check_urdf (liburdfdom-tools) is not installed")
    with subprocess.Popen([check_urdf, "/dev/stdin"], stdin=subprocess.PIPE, stdout=subprocess.PIPE) as run:
        out, _ = run.communicate(CHAIN.encode(), timeout=60)
    assert run.returncode == 0 and b"Successfully Parsed XML" in out


@pytest.fixture
def alex() -> pathlib.Path:
    try:
        path = erd_share() / "example-robot-data" / "robots" / ALEX
    except Exception:  # importlib.metadata.PackageNotFoundError: not installed
        pytest.skip("example-robot-data is not installed")
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {ALEX}")
    return path


def test_alex_s_eight_fingers_load_and_pose_as_pinocchio_without_mimic(alex: pathlib.Path) -> None:
    robot = kinfk.load(alex)
    undefined = [f for f in robot.findings if f.code == "mimic-undefined"]
    assert sorted(f.location.element for f in undefined) == sorted(f"joint '{name}'" for name in FINGERS)
    assert not any(f.blocking for f in undefined)
    assert set(FINGERS) <= set(robot.joint_names)  # each one independent, as pinocchio reads it
    text = alex.read_text()
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text)
    assert sorted(robot.joint_names) == sorted(model.names[j] for j in range(1, model.njoints) if model.joints[j].nq in (1, 2))
    qs = _configurations(robot, SEED + 23)
    names, full = _with_followers(robot, qs)
    expected = _pinocchio_without_mimic(text, names, robot.link_names, full)
    batch = robot.fk(qs)
    for k in range(len(qs)):
        for link in robot.link_names:
            np.testing.assert_allclose(batch[link][k], expected[k][link], rtol=0, atol=ORACLE_TOL, err_msg=link)


def _lines_of(text: str, needle: str) -> list[int]:
    return [n for n, line in enumerate(text.splitlines(), 1) if needle in line]


def test_followers_in_other_branches_and_before_the_leader_in_the_file(tree: pathlib.Path) -> None:
    robot = kinfk.load(tree)
    assert sorted(robot.joint_names) == ["f", "i", "m"]
    folds = {name: (m.joint, m.multiplier, m.offset) for name, m in robot.model.mimic_of.items()}
    assert folds.keys() == TREE_FOLDS.keys()
    for name, (leader, multiplier, offset) in TREE_FOLDS.items():
        assert folds[name][0] == leader, name
        assert folds[name][1:] == pytest.approx((multiplier, offset), abs=1e-15), name
    undefined = [f for f in robot.findings if f.code == "mimic-undefined"]
    assert [(f.location.line, f.location.element, f.blocking) for f in undefined] == [
        (_lines_of(TREE, 'joint="nowhere"')[0], "joint 'f'", False),
        (_lines_of(TREE, 'joint="also_nowhere"')[0], "joint 'm'", False),
    ]
    assert [f.code for f in robot.findings if f.severity == "error"] == ["mimic-undefined"] * 2
    qs = _configurations(robot, SEED + 1)
    names, full = _with_followers(robot, qs)
    expected = _pinocchio_without_mimic(TREE, names, robot.link_names, full)
    batch = robot.fk(qs)
    for k in range(len(qs)):
        for link in robot.link_names:
            np.testing.assert_allclose(batch[link][k], expected[k][link], rtol=0, atol=ORACLE_TOL, err_msg=link)


@pytest.mark.parametrize("text", [CHAIN, TREE], ids=["chain", "tree"])
@pytest.mark.parametrize("frame", ["world", "local"])
def test_jacobian_columns_are_pinocchio_s_without_mimic_summed_by_the_chain_rule(
    tmp_path: pathlib.Path, text: str, frame: str
) -> None:
    """Column j of kinfk's Jacobian is d(twist)/d(q_j): pinocchio (mimic off) has a column for every
    joint, and a follower x with value a * q_j + b adds a times its column to j's."""
    pin = pytest.importorskip("pinocchio")
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    robot = kinfk.load(path)
    model = pin.buildModelFromXML(text)
    data = model.createData()
    reference = {"world": pin.LOCAL_WORLD_ALIGNED, "local": pin.LOCAL}[frame]
    for q in _configurations(robot, SEED + 2, n=3):
        values = dict(zip(robot.joint_names, q, strict=True))
        weights: dict[str, dict[str, float]] = {name: {name: 1.0} for name in robot.joint_names}
        for follower, mimic in robot.model.mimic_of.items():
            values[follower] = mimic.multiplier * values[mimic.joint] + mimic.offset
            weights[mimic.joint][follower] = mimic.multiplier
        pin.computeJointJacobians(model, data, pinocchio_q(pin, model, values))
        pin.updateFramePlacements(model, data)
        for link in robot.link_names:
            J_pin = pin.getFrameJacobian(model, data, model.getFrameId(link, pin.BODY), reference)
            expected = np.zeros((6, robot.dof))
            for column, name in enumerate(robot.joint_names):
                for joint, weight in weights[name].items():
                    expected[:, column] += weight * J_pin[:, model.joints[model.getJointId(joint)].idx_v]
            np.testing.assert_allclose(robot.jacobian(link, q, frame=frame), expected, rtol=0, atol=ORACLE_TOL, err_msg=link)


@pytest.mark.parametrize("command", [["pose"], ["chain", "--to", "v"], ["tree"], ["info"]], ids=["pose", "chain", "tree", "info"])
def test_the_command_line_names_the_error_count_in_one_line_and_goes_on(
    tree: pathlib.Path, command: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*command, str(tree)]) == 0
    err = capsys.readouterr().err
    (said,) = [line for line in err.splitlines() if "lists them" in line]  # one line, naming the first error
    assert said.startswith(f"kinfk: {tree}:") and " error mimic-undefined " in said
    assert said.endswith(f"(the first of 2 errors; none blocks posing; kinfk check {tree} lists them)")
    assert "Traceback" not in err


def test_a_follower_s_value_is_refused_as_input_and_the_leader_s_accepted(tree: pathlib.Path) -> None:
    """q names the independent joints only: f (whose leader is undefined) takes a value, its followers not."""
    robot = kinfk.load(tree)
    poses = robot.fk({"i": 0.1, "f": 0.2, "m": -0.3})
    assert set(poses) == set(robot.link_names)
    with pytest.raises(kinfk.KinfkError, match="'g'"):
        robot.fk({"i": 0.1, "f": 0.2, "m": -0.3, "g": 0.4})
