"""Python habits: ``robot.configuration(mapping, default=0.0)``, the documented bridge from a partial
name -> value mapping to ``q``, and ``robot.transform(a, b)``'s argument order against yourdfpy's
``get_transform(frame_to, frame_from)`` (and tf2's ``lookup_transform(target, source)``).

Golden values are the planar 2R arm's closed form (l1 = 1.0 m, l2 = 0.5 m: README, robots/); the
transform order is checked against yourdfpy on example-robot-data's Panda.
"""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import ORACLE_TOL, ROBOTS, SEED, erd_share

PLANAR = ROBOTS / "planar_2r.urdf"
L1, L2 = 1.0, 0.5
UR5 = ROBOTS / "ur5.urdf"
PANDA = erd_share() / "example-robot-data" / "robots" / "panda_description" / "urdf" / "panda.urdf"
PANDA_PAIRS = [("panda_link3", "panda_hand"), ("panda_hand", "panda_link0"), ("panda_leftfinger", "panda_rightfinger")]


@pytest.fixture(scope="module")
def planar() -> kinfk.Robot:
    return kinfk.load(PLANAR)


# --- configuration(): what it builds ----------------------------------------------------------------
def test_joints_left_out_take_the_default(planar: kinfk.Robot) -> None:
    assert planar.joint_names == ("shoulder", "elbow")
    q = planar.configuration({"elbow": math.pi / 2})
    assert q.shape == (2,) and q.tolist() == [0.0, math.pi / 2]
    np.testing.assert_allclose(planar.pose("tool", q)[:3, 3], [L1, L2, 0.0], rtol=0, atol=1e-15)
    assert planar.configuration({"shoulder": 0.25}, default=0.5).tolist() == [0.25, 0.5]
    assert planar.configuration().tolist() == [0.0, 0.0] == planar.configuration({}).tolist()


def test_a_full_mapping_gives_what_fk_takes_of_it(planar: kinfk.Robot) -> None:
    values = {"elbow": -0.3, "shoulder": 1.1}  # not in joint_names order
    q = planar.configuration(values)
    assert q.tolist() == [1.1, -0.3]
    assert np.array_equal(planar.fk(q).array, planar.fk(values).array)


def test_arrays_give_a_batch(planar: kinfk.Robot) -> None:
    q = planar.configuration({"elbow": np.array([0.0, 0.1, 0.2])}, default=-1.0)
    assert q.shape == (3, 2)
    assert q.tolist() == [[-1.0, 0.0], [-1.0, 0.1], [-1.0, 0.2]]
    assert planar.fk(q)["tool"].shape == (3, 4, 4)


def test_the_result_is_a_new_writeable_array(planar: kinfk.Robot) -> None:
    values = {"elbow": np.array([0.1, 0.2])}
    q = planar.configuration(values)
    q[:] = 7.0
    assert values["elbow"].tolist() == [0.1, 0.2]


def test_same_as_the_cli_fills_the_joints_not_given(capsys: pytest.CaptureFixture[str]) -> None:
    robot = kinfk.load(UR5)
    assert main(["pose", str(UR5), "-q", "elbow_joint=0.5", "--link", "tool0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert np.array_equal(
        np.array(out["poses"]["tool0"]["matrix"]), robot.pose("tool0", robot.configuration({"elbow_joint": 0.5}))
    )


# --- configuration(): what it refuses ---------------------------------------------------------------
def test_an_unknown_name_is_an_unknown_name_error(planar: kinfk.Robot) -> None:
    with pytest.raises(kinfk.UnknownNameError, match="unknown joint 'elbw'; did you mean 'elbow'"):
        planar.configuration({"elbw": 1.0})
    with pytest.raises(kinfk.UnknownNameError, match="tool_joint"):  # fixed: not part of q
        planar.configuration({"tool_joint": 1.0})


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_values_are_refused(planar: kinfk.Robot, bad: float) -> None:
    with pytest.raises(kinfk.ConfigurationError, match=r"q\['elbow'\] holds NaN or infinite values"):
        planar.configuration({"elbow": bad})
    with pytest.raises(kinfk.ConfigurationError, match=r"q\['shoulder'\]"):
        planar.configuration({"elbow": 0.5, "shoulder": np.array([0.0, bad])})
    with pytest.raises(kinfk.ConfigurationError, match=r"default=.*expected a finite number"):
        planar.configuration({"elbow": 0.0}, default=bad)


@pytest.mark.parametrize(
    ("values", "default", "message"),
    [
        ([0.1, 0.2], 0.0, "expected a mapping joint name -> value"),
        ({"elbow": "abc"}, 0.0, "q\\['elbow'\\] is not numbers"),
        ({"elbow": [[0.1]]}, 0.0, "numbers or 1-D arrays"),
        ({"elbow": [0.1, 0.2], "shoulder": [0.1, 0.2, 0.3]}, 0.0, "different lengths"),
        ({"elbow": 0.1}, [0.0, 0.0], "default=.*expected a finite number"),
    ],
    ids=["vector", "text", "2-d", "lengths", "default-vector"],
)
def test_other_bad_values_are_configuration_errors(planar: kinfk.Robot, values: object, default: object, message: str) -> None:
    with pytest.raises(kinfk.ConfigurationError, match=message):
        planar.configuration(values, default=default)  # type: ignore[arg-type]


# --- transform(a, b) and its neighbours' argument orders --------------------------------------------
def test_transform_matches_yourdfpy_get_transform_with_the_arguments_swapped() -> None:
    """tf2's ``lookup_transform(target_frame, source_frame)`` takes data in source_frame to
    target_frame, i.e. ``p_target = T @ p_source``: kinfk's ``T_a_b`` with a = target, b = source
    (the same order). yourdfpy's ``get_transform(frame_to, frame_from)`` is the pose of frame_to in
    frame_from: the same matrix with the frames given the other way round."""
    yourdfpy = pytest.importorskip("yourdfpy")
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    reference = yourdfpy.URDF.load(str(PANDA), load_meshes=False, load_collision_meshes=False, build_scene_graph=True)
    robot = kinfk.load(PANDA)
    lower, upper = robot.limits
    for q in np.random.default_rng(SEED).uniform(lower, upper, size=(3, robot.dof)):
        reference.update_cfg(dict(zip(robot.joint_names, q.tolist(), strict=True)))
        for a, b in PANDA_PAIRS:
            T_a_b = robot.transform(a, b, q)
            expected = reference.get_transform(frame_to=b, frame_from=a)
            np.testing.assert_allclose(T_a_b, expected, rtol=0, atol=ORACLE_TOL, err_msg=f"{a}, {b}")
            assert not np.allclose(T_a_b, reference.get_transform(frame_to=a, frame_from=b), atol=1e-6)  # the order matters
            p_b = np.array([0.1, -0.2, 0.3, 1.0])  # a point fixed in b, in a: p_a = T_a_b @ p_b
            p_a = np.linalg.inv(reference.get_transform(a)) @ reference.get_transform(b) @ p_b
            np.testing.assert_allclose(T_a_b @ p_b, p_a, rtol=0, atol=ORACLE_TOL)


def test_transform_of_the_planar_arm_in_closed_form(planar: kinfk.Robot) -> None:
    # elbow at 90 deg, shoulder at 0: the tool at (l1, l2, 0) in the base frame (the closed form)
    q = planar.configuration({"elbow": math.pi / 2})
    T_root_tool = planar.transform(planar.root, "tool", q)
    np.testing.assert_allclose(T_root_tool[:3, 3], [L1, L2, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(planar.transform("tool", planar.root, q), np.linalg.inv(T_root_tool), rtol=0, atol=1e-15)
