"""kinfk against two independent implementations on every URDF example-robot-data ships.

yourdfpy (pure Python, trimesh transformations) and pinocchio (C++) are the oracles: at seeded
random configurations within limits, every link's T_root_link must agree to ORACLE_TOL, on each
kernel (compiled and NumPy: the oracles' poses are computed once per file and compared with both).
Files kinfk refuses are listed in REFUSED with the reason, and the test asserts that exact refusal.
"""

from __future__ import annotations

import functools
import logging
import pathlib

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, SEED, erd_id, erd_urdfs, pinocchio_q

FILES = erd_urdfs()
CONFIGS_PER_FILE = 4

# Files kinfk refuses, with the finding code it must report and why the file is truly broken.
REFUSED = {
    # <robot> without name and without links: nothing to pose (yourdfpy raises KeyError 'name').
    "ur_description/urdf/ur3.urdf": {"robot-name-missing", "no-links"},
}
# Its fingers mimic 'index_q1' etc., which do not exist (the joints are 'Left_index_q1', ...):
# kinfk reads them as independent joints, as urdfdom does; yourdfpy silently poses them as
# "0 + offset" and pinocchio with mimic rejects the file, so tests/urdf/test_mimic_undefined_leader.py
# compares it with pinocchio without mimic instead.
UNDEFINED_LEADERS = {"alex_description/urdf/alex_psyonic_hands.urdf"}
# pinocchio rejects these ("The parent joint of the mimic joint is not in the kinematic tree"):
# their mimic leaders come after the follower or sit on another branch. kinfk and yourdfpy load them.
PINOCCHIO_REJECTS = {
    "talos_data/robots/talos_full_v2.urdf",
    "talos_data/robots/talos_full_v2_box.urdf",
    "romeo_description/urdf/romeo.urdf",
}


def test_example_robot_data_is_complete() -> None:
    assert len(FILES) >= 60, "example-robot-data ships about 69 URDFs"
    assert set(REFUSED) | PINOCCHIO_REJECTS | UNDEFINED_LEADERS <= {erd_id(f) for f in FILES}


def _configurations(robot: kinfk.Robot, seed: int) -> np.ndarray:
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(CONFIGS_PER_FILE, robot.dof))


def _load_or_refusal(path: pathlib.Path) -> kinfk.Robot | None:
    rid = erd_id(path)
    if rid in REFUSED:
        with pytest.raises(kinfk.InvalidRobotError) as info:
            kinfk.load(path)
        assert {f.code for f in info.value.findings} == REFUSED[rid]
        assert str(path) in str(info.value)
        return None
    if rid in UNDEFINED_LEADERS:
        assert {f.code for f in kinfk.load(path).findings if f.severity == "error"} == {"mimic-undefined"}
        return None
    return kinfk.load(path)


@functools.cache
def _yourdfpy_poses(
    path: pathlib.Path, links: tuple[str, ...], qs: tuple[tuple[float, ...], ...]
) -> tuple[tuple[str, ...], list]:
    """yourdfpy's actuated joint names, and its T_root_link of ``links`` at each row of ``qs``."""
    yourdfpy = pytest.importorskip("yourdfpy")
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    reference = yourdfpy.URDF.load(str(path), load_meshes=False, load_collision_meshes=False, build_scene_graph=True)
    poses = []
    for q in qs:
        reference.update_cfg(np.array(q))
        poses.append({link: reference.get_transform(link, reference.base_link) for link in links})
    return tuple(reference.actuated_joint_names), poses


@functools.cache
def _pinocchio_poses(
    path: pathlib.Path, joint_names: tuple[str, ...], links: tuple[str, ...], qs: tuple[tuple[float, ...], ...]
) -> list:
    """pinocchio's T_root_link (frames of type BODY) of ``links`` at each row of ``qs``."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    frames = {link: model.getFrameId(link, pin.BODY) for link in links}
    assert all(fid < len(model.frames) for fid in frames.values())
    poses = []
    for q in qs:
        pin.framesForwardKinematics(model, data, pinocchio_q(pin, model, dict(zip(joint_names, q, strict=True))))
        poses.append({link: data.oMf[fid].homogeneous.copy() for link, fid in frames.items()})
    return poses


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_against_yourdfpy(path: pathlib.Path, kernel: str) -> None:
    robot = _load_or_refusal(path)
    if robot is None:
        return
    qs = _configurations(robot, SEED)
    joint_names, expected = _yourdfpy_poses(path, robot.link_names, tuple(map(tuple, qs)))
    assert joint_names == robot.joint_names
    batch = robot.fk(qs)
    for i, q in enumerate(qs):
        for link in robot.link_names:
            np.testing.assert_allclose(
                batch[link][i], expected[i][link], rtol=0, atol=ORACLE_TOL, err_msg=f"{link} at q={q.tolist()}"
            )


@pytest.mark.parametrize("path", FILES, ids=erd_id)
def test_against_pinocchio(path: pathlib.Path, kernel: str) -> None:
    robot = _load_or_refusal(path)
    if robot is None:
        return
    pin = pytest.importorskip("pinocchio")
    # kinfk's mimic-portability warning predicts exactly which files pinocchio refuses.
    assert any(f.code == "mimic-portability" for f in robot.findings) == (erd_id(path) in PINOCCHIO_REJECTS)
    if erd_id(path) in PINOCCHIO_REJECTS:
        with pytest.raises(ValueError, match="mimic"):
            pin.buildModelFromUrdf(str(path), mimic=True)
        return
    qs = _configurations(robot, SEED + 1)
    expected = _pinocchio_poses(path, robot.joint_names, robot.link_names, tuple(map(tuple, qs)))
    batch = robot.fk(qs)
    for i in range(len(qs)):
        for link in robot.link_names:
            np.testing.assert_allclose(batch[link][i], expected[i][link], rtol=0, atol=ORACLE_TOL, err_msg=link)
