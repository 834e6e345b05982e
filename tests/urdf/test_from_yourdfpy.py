"""``kinfk.from_yourdfpy``: a ``yourdfpy.URDF`` object gives the model ``kinfk.load`` gives its file.

On every example-robot-data URDF yourdfpy loads: the same joints, links, geometry, C_i (to
ORACLE_TOL: origins travel as xyz and rpy of yourdfpy's matrices) and poses at seeded random
configurations; findings are the file's less what yourdfpy drops while parsing. An object edited in
memory gives the edited kinematics (the planar 2R closed form), and never the file's.
"""

from __future__ import annotations

import functools
import logging
import pathlib
import re
import shutil
import subprocess
import sys
from typing import Any

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, REPO, SEED, erd_id, erd_urdfs

yourdfpy = pytest.importorskip("yourdfpy")
logging.getLogger("yourdfpy").setLevel(logging.ERROR)

FILES = erd_urdfs()
CONFIGS_PER_FILE = 4
# Findings of a file that its yourdfpy object cannot carry: yourdfpy keeps no unknown element or attribute.
DROPPED_BY_YOURDFPY = {"element-unknown", "attribute-unknown"}


def _parse(path: pathlib.Path) -> Any:
    """yourdfpy's object for ``path``, parsed only (no meshes, no scene graph: the fastest load)."""
    return yourdfpy.URDF.load(str(path), load_meshes=False, load_collision_meshes=False, build_scene_graph=False)


@functools.cache
def _pair(path: pathlib.Path) -> tuple[kinfk.Robot, kinfk.Robot]:
    """``kinfk.load(path)`` and ``kinfk.from_yourdfpy`` of yourdfpy's object for it; skips files
    yourdfpy refuses, and checks that a file kinfk refuses is refused from the object the same way."""
    try:
        urdf = _parse(path)
    except Exception as err:  # yourdfpy raises KeyError, ValueError, ... for what it refuses
        pytest.skip(f"yourdfpy refuses {erd_id(path)}: {type(err).__name__} {err}")
    try:
        robot = kinfk.load(path)
    except kinfk.InvalidRobotError as err:
        with pytest.raises(kinfk.InvalidRobotError) as info:
            kinfk.from_yourdfpy(urdf)
        assert {(f.code, f.location.element) for f in info.value.findings} == {(f.code, f.location.element) for f in err.findings}
        pytest.skip(f"kinfk refuses {erd_id(path)} (and its yourdfpy object alike): {err}")
    return robot, kinfk.from_yourdfpy(urdf)


def test_the_files_yourdfpy_or_kinfk_refuses_are_the_known_ones() -> None:
    refused = set()
    for path in FILES:
        try:
            _pair(path)
        except pytest.skip.Exception:
            refused.add(erd_id(path))
    # ur3.urdf: no robot name and no links (yourdfpy: KeyError 'name'). (alex_psyonic_hands, whose
    # mimics name joints that do not exist, loads: mimic-undefined does not block.)
    assert refused == {"ur_description/urdf/ur3.urdf"}


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_joints_equal_the_file_s(path: pathlib.Path) -> None:
    robot, converted = _pair(path)
    assert converted.joint_names == robot.joint_names
    assert [j.name for j in converted.joints] == [j.name for j in robot.joints]
    for joint, other in zip(robot.joints, converted.joints, strict=True):
        assert (other.type, other.parent, other.child, other.limit) == (joint.type, joint.parent, joint.child, joint.limit)
        assert np.array_equal(other.axis, joint.axis), joint.name
        assert np.abs(other.origin - joint.origin).max() <= ORACLE_TOL, joint.name
        mimic, other_mimic = joint.mimic, other.mimic
        assert (mimic is None) == (other_mimic is None), joint.name
        if mimic is not None and other_mimic is not None:
            assert (other_mimic.joint, other_mimic.multiplier, other_mimic.offset) == (
                mimic.joint,
                mimic.multiplier,
                mimic.offset,
            )
    folded = {name: (m.joint, m.multiplier, m.offset) for name, m in robot.model.mimic_of.items()}
    assert {name: (m.joint, m.multiplier, m.offset) for name, m in converted.model.mimic_of.items()} == folded


def _same_origin(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(a - b).max() <= ORACLE_TOL)


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_links_equal_the_file_s(path: pathlib.Path) -> None:
    robot, converted = _pair(path)
    assert converted.link_names == robot.link_names
    assert [link.name for link in converted.model.links] == [link.name for link in robot.model.links]
    for link, other in zip(robot.model.links, converted.model.links, strict=True):
        assert (link.inertial is None) == (other.inertial is None), link.name
        if link.inertial is not None and other.inertial is not None:
            assert other.inertial.mass == link.inertial.mass, link.name
            assert np.array_equal(other.inertial.inertia, link.inertial.inertia), link.name
            assert _same_origin(other.inertial.origin, link.inertial.origin), link.name
        for mine, theirs in ((link.visuals, other.visuals), (link.collisions, other.collisions)):
            assert len(theirs) == len(mine), link.name
            for item, other_item in zip(mine, theirs, strict=True):
                g, h = item.geometry, other_item.geometry
                assert (h.kind, h.size, h.filename, h.scale) == (g.kind, g.size, g.filename, g.scale), link.name
                assert other_item.name == item.name and _same_origin(other_item.origin, item.origin), link.name
        for visual, other_visual in zip(link.visuals, other.visuals, strict=True):
            m, n = visual.material, other_visual.material
            assert (n and (n.name, n.rgba, n.texture)) == (m and (m.name, m.rgba, m.texture)), link.name
    assert {name: (m.rgba, m.texture) for name, m in converted.model.materials.items()} == {
        name: (m.rgba, m.texture) for name, m in robot.model.materials.items()
    }


def _lines(message: str) -> str:
    """A message without its line numbers ("first at line 12"): they count in the text written from the object."""
    return re.sub(r"\blines? [0-9][0-9, ]*", "line N", message)


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_findings_are_the_file_s_less_what_yourdfpy_drops(path: pathlib.Path) -> None:
    robot, converted = _pair(path)
    ours = {(f.code, f.severity, f.location.element, _lines(f.message)) for f in robot.findings}
    theirs = {(f.code, f.severity, f.location.element, _lines(f.message)) for f in converted.findings}
    assert theirs <= ours
    assert {code for code, *_ in ours - theirs} <= DROPPED_BY_YOURDFPY
    assert {f.location.file for f in converted.findings} <= {f"<yourdfpy {converted.model.name}>"}


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_poses_equal_the_file_s(path: pathlib.Path) -> None:
    robot, converted = _pair(path)
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    qs = np.random.default_rng(SEED).uniform(lower, upper, size=(CONFIGS_PER_FILE, robot.dof))
    expected, got = robot.fk(qs), converted.fk(qs)
    assert got.names == expected.names
    assert np.abs(got.array - expected.array).max(initial=0.0) <= ORACLE_TOL


# --- objects edited in memory, and what is refused ---------------------------------------------------
PLANAR = REPO / "robots" / "planar_2r.urdf"  # l1 = 1.0 m, l2 = 0.5 m; see the file's comment


def _joint(urdf: Any, name: str) -> Any:
    return next(j for j in urdf.robot.joints if j.name == name)


def test_an_edited_origin_gives_the_edited_kinematics(tmp_path: pathlib.Path) -> None:
    """The elbow moved to l1 = 0.7 m in memory: the tool follows the planar 2R closed form
    x = l1 cos q1 + l2 cos(q1 + q2), y = l1 sin q1 + l2 sin(q1 + q2) with the new l1, and the
    file (deleted meanwhile) is not read again."""
    copy = tmp_path / "planar_2r.urdf"
    shutil.copy(PLANAR, copy)
    urdf = _parse(copy)
    copy.unlink()
    origin = np.eye(4)
    origin[0, 3] = 0.7
    _joint(urdf, "elbow").origin = origin
    robot = kinfk.from_yourdfpy(urdf)
    assert np.array_equal(robot.joint("elbow").origin, origin)
    q1, q2 = 0.4, -1.1
    tool = robot.fk([q1, q2])["tool"]
    expected = [0.7 * np.cos(q1) + 0.5 * np.cos(q1 + q2), 0.7 * np.sin(q1) + 0.5 * np.sin(q1 + q2), 0.0]
    assert np.abs(tool[:3, 3] - expected).max() <= ORACLE_TOL
    assert np.abs(kinfk.load(PLANAR).fk([q1, q2])["tool"][:3, 3] - expected).max() > 0.1  # the file's robot differs


def test_an_edited_rotation_matches_yourdfpy_s_own_poses() -> None:
    """An elbow origin turned in memory (a rotation yourdfpy composes itself): kinfk's poses of
    the converted object equal yourdfpy's poses of the same object (its scene graph built after the edit)."""
    urdf = _parse(PLANAR)
    _joint(urdf, "elbow").origin = yourdfpy.urdf.tra.compose_matrix(translate=[1.0, 0.2, -0.1], angles=[0.3, -1.2, 2.5])
    _joint(urdf, "shoulder").axis = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
    robot = kinfk.from_yourdfpy(urdf)
    reference = yourdfpy.URDF(robot=urdf.robot, load_meshes=False, build_scene_graph=True)
    for q in ([0.0, 0.0], [0.4, -1.1], [-2.9, 3.0]):
        reference.update_cfg(np.array(q))
        poses = robot.fk(q)
        for link in robot.link_names:
            assert np.abs(poses[link] - reference.get_transform(link, reference.base_link)).max() <= ORACLE_TOL, link


def test_an_edited_mimic_is_read() -> None:
    urdf = _parse(PLANAR)
    _joint(urdf, "elbow").mimic = yourdfpy.urdf.Mimic(joint="shoulder", multiplier=-2.0, offset=0.25)
    robot = kinfk.from_yourdfpy(urdf)
    assert robot.joint_names == ("shoulder",)
    mimic = robot.model.mimic_of["elbow"]
    assert (mimic.joint, mimic.multiplier, mimic.offset) == ("shoulder", -2.0, 0.25)


def test_a_zero_axis_is_refused_a_bad_limit_reported_as_in_a_file() -> None:
    urdf = _parse(PLANAR)
    _joint(urdf, "elbow").axis = np.zeros(3)
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.from_yourdfpy(urdf)
    assert [(f.code, f.location.element) for f in info.value.findings] == [("axis-zero", "joint 'elbow'")]
    assert "<yourdfpy planar_2r>:" in str(info.value)
    urdf = _parse(PLANAR)
    _joint(urdf, "shoulder").limit.lower = 2.0
    _joint(urdf, "shoulder").limit.upper = 1.0
    robot = kinfk.from_yourdfpy(urdf)
    assert [(f.code, f.location.element) for f in robot.findings] == [("limit-inverted", "joint 'shoulder'")]
    _joint(urdf, "elbow").limit = None  # limit-missing: an error that leaves the poses defined
    assert "limit-missing" in {f.code for f in kinfk.from_yourdfpy(urdf).findings}
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.from_yourdfpy(urdf, strict=True)
    assert [(f.code, f.location.element) for f in info.value.findings] == [("limit-missing", "joint 'elbow'")]


def test_a_link_removed_in_memory_is_a_tree_error() -> None:
    urdf = _parse(PLANAR)
    urdf.robot.links = [link for link in urdf.robot.links if link.name != "link2"]
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.from_yourdfpy(urdf)
    assert {f.code for f in info.value.findings} == {"link-undefined"}


@pytest.mark.parametrize(
    "origin",
    [np.diag([2.0, 1.0, 1.0, 1.0]), np.diag([-1.0, 1.0, 1.0, 1.0]), np.full((4, 4), np.nan), np.eye(3)],
    ids=["scaled", "reflection", "nan", "3x3"],
)
def test_an_origin_that_is_not_rigid_is_an_argument_error(origin: np.ndarray) -> None:
    urdf = _parse(PLANAR)
    _joint(urdf, "elbow").origin = origin
    with pytest.raises(kinfk.ArgumentError, match="joint 'elbow': origin"):
        kinfk.from_yourdfpy(urdf)


@pytest.mark.parametrize("value", [str(PLANAR), PLANAR, None, kinfk.load(PLANAR)], ids=["str", "path", "none", "robot"])
def test_anything_but_a_yourdfpy_urdf_is_an_argument_error(value: object) -> None:
    with pytest.raises(kinfk.ArgumentError, match=r"expects a yourdfpy\.URDF, got .*kinfk\.load") as info:
        kinfk.from_yourdfpy(value)
    assert isinstance(info.value, ValueError)


def test_import_kinfk_does_not_import_yourdfpy() -> None:
    code = "import sys, kinfk; kinfk.from_yourdfpy; print('yourdfpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
