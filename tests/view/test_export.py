"""Robot.scene and ``kinfk export``: posed geometry against bounds worked out here from the URDF's
own sizes and kinfk.robot.fk poses (and, for meshes, the file's vertices read with trimesh), and the
files trimesh writes read back."""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

import kinfk
from kinfk.cli import main
from kinfk.parts.export import CYLINDER_SECTIONS, FORMATS, scene_bytes

from conftest import FLOAT32_TOL, ROBOTS, SEED, erd_share, one_line, run_cli

PRIMITIVE_ROBOTS = sorted(ROBOTS.glob("*.urdf"))
CURVED_TOL = 0.01  # of the radius: an icosphere (642 vertices) and a 48-gon rim lie inside their shape by less
assert 1 - np.cos(np.pi / CYLINDER_SECTIONS) < CURVED_TOL


def _random_q(robot: kinfk.Robot, rng: np.random.Generator) -> np.ndarray:
    lower, upper = robot.limits
    return rng.uniform(np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi))


def _exact_bounds(robot: kinfk.Robot, q: np.ndarray, collision: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """The AABB of every box, cylinder and sphere, worked out from their URDF sizes, and the
    largest radius of a curved one (which a mesh approximates from inside)."""
    poses = robot.fk(q)
    lows, highs, radius = [], [], 0.0
    for link in robot.model.links:
        for item in link.collisions if collision else link.visuals:
            T = poses[link.name] @ item.origin
            R, t = T[:3, :3], T[:3, 3]
            g = item.geometry
            if g.kind == "box":
                half = np.asarray(g.size) / 2
                corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
                world = corners @ R.T + t
                lows.append(world.min(axis=0))
                highs.append(world.max(axis=0))
                continue
            if g.kind == "sphere":
                r, extent = g.size[0], np.full(3, g.size[0])
            elif g.kind == "capsule":
                r, length = g.size  # a segment along z, swept by a ball
                extent = length / 2 * np.abs(R[:, 2]) + r
            else:
                assert g.kind == "cylinder", g.kind
                r, length = g.size
                a = R[:, 2]  # the cylinder's axis in the root frame: its caps' rims reach r sqrt(1 - a_i^2)
                extent = length / 2 * np.abs(a) + r * np.sqrt(np.clip(1 - a**2, 0, None))
            radius = max(radius, r)
            lows.append(t - extent)
            highs.append(t + extent)
    return np.min(lows, axis=0), np.max(highs, axis=0), radius


@pytest.mark.parametrize(
    ("urdf", "collision"),
    [(p, c) for p in PRIMITIVE_ROBOTS for c in (False, True) if p.stem != "wrist_quat" or not c],  # it has no collisions
    ids=lambda v: v.stem if isinstance(v, Path) else "collision" if v else "visual",
)
def test_scene_bounds_are_the_posed_shapes_bounds(urdf: Path, collision: bool) -> None:
    robot = kinfk.load(urdf)
    rng = np.random.default_rng(SEED)
    for _ in range(3):
        q = _random_q(robot, rng)
        low, high, radius = _exact_bounds(robot, q, collision)
        bounds = robot.scene(q, collision).bounds
        tol = FLOAT32_TOL + CURVED_TOL * radius
        assert np.all(bounds[0] >= low - FLOAT32_TOL) and np.all(bounds[0] <= low + tol), (bounds[0], low)
        assert np.all(bounds[1] <= high + FLOAT32_TOL) and np.all(bounds[1] >= high - tol), (bounds[1], high)


def _mesh_bounds(robot: kinfk.Robot, q: np.ndarray) -> np.ndarray:
    """Every visual mesh's vertices, read here with trimesh, scaled, placed and bounded."""
    poses, points = robot.fk(q), []
    for link in robot.model.links:
        for visual in link.visuals:
            g = visual.geometry
            assert g.kind == "mesh" and g.filename is not None
            path = erd_share() / g.filename.removeprefix("package://")
            vertices = np.asarray(trimesh.load(path, force="mesh", process=False).vertices) * g.scale
            T = poses[link.name] @ visual.origin
            points.append(vertices @ T[:3, :3].T + T[:3, 3])
    every = np.concatenate(points)
    return np.array([every.min(axis=0), every.max(axis=0)])


def test_mesh_robot_scene_bounds_are_its_scaled_posed_mesh_files() -> None:
    urdf = erd_share() / "example-robot-data/robots/quadruped_description/urdf/quadruped.urdf"
    robot = kinfk.load(urdf)
    assert any(v.geometry.scale != (1.0, 1.0, 1.0) for link in robot.model.links for v in link.visuals)
    rng = np.random.default_rng(SEED)
    for _ in range(2):
        q = _random_q(robot, rng)
        scene = robot.scene(q)
        assert len(scene.graph.nodes_geometry) == sum(len(link.visuals) for link in robot.model.links)
        np.testing.assert_allclose(scene.bounds, _mesh_bounds(robot, q), atol=FLOAT32_TOL)


def _world_vertices(scene: trimesh.Scene) -> dict[str, np.ndarray]:
    out = {}
    for node in scene.graph.nodes_geometry:
        T, name = scene.graph[node]
        v = np.asarray(scene.geometry[name].vertices, dtype=float)
        out[node] = v @ T[:3, :3].T + T[:3, 3]
    return out


def test_a_glb_read_back_has_the_scene_s_nodes_vertices_and_colours() -> None:
    robot = kinfk.load(erd_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf")
    q = robot.configuration({"panda_joint2": 0.4, "panda_joint4": -1.2})
    scene = robot.scene(q)
    back = trimesh.load(io.BytesIO(scene_bytes(scene, ".glb")), file_type="glb", force="scene", process=False)
    ours, theirs = _world_vertices(scene), _world_vertices(back)
    assert set(theirs) == set(ours) and "panda_link4/visual/0" in ours
    for node, vertices in ours.items():
        np.testing.assert_allclose(theirs[node], vertices.astype(np.float32), atol=FLOAT32_TOL, err_msg=node)


def test_shape_colours_are_the_urdf_materials() -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    scene = robot.scene(np.zeros(robot.dof))
    grey = robot.model.materials["grey"].rgba
    assert grey is not None
    material = scene.geometry["base/visual/0"].visual.material
    np.testing.assert_allclose(np.asarray(material.baseColorFactor) / 255, grey, atol=1 / 255)


@pytest.mark.parametrize("suffix", [s for s in FORMATS if s != ".glb"])
def test_other_formats_are_written_and_read_back_with_the_same_triangles(suffix: str) -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    scene = robot.scene(robot.configuration({"elbow_joint": 1.0}))
    back = trimesh.load(io.BytesIO(scene_bytes(scene, suffix)), file_type=suffix[1:], force="mesh", process=False)
    assert len(back.faces) == sum(len(scene.geometry[scene.graph[n][1]].faces) for n in scene.graph.nodes_geometry)
    np.testing.assert_allclose(back.bounds, scene.bounds, atol=FLOAT32_TOL)


TWO_LINKS = """<robot name="two">
<link name="a">
  <visual><geometry><box size="1 2 3"/></geometry></visual>
  <collision><origin xyz="0 0 5"/><geometry><sphere radius="0.5"/></geometry></collision>
</link>
<link name="b"><visual><geometry><mesh filename="{mesh}"/></geometry></visual>
  <visual><origin xyz="10 0 0"/><geometry><box size="1 1 1"/></geometry></visual></link>
<joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def _two_links(tmp_path: Path, mesh: str = "broken.stl") -> kinfk.Robot:
    (tmp_path / "broken.stl").write_bytes(b"solid nothing\nthis is not an STL\n")
    urdf = tmp_path / "two.urdf"
    urdf.write_text(TWO_LINKS.format(mesh=mesh))
    return kinfk.load(urdf)


def test_the_collision_flag_picks_the_collision_geometry(tmp_path: Path) -> None:
    robot = _two_links(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the broken mesh, tested below
        visual = robot.scene([0.0])
    collision = robot.scene([0.0], collision=True)
    assert set(visual.graph.nodes_geometry) == {"a/visual/0", "b/visual/1"}
    assert set(collision.graph.nodes_geometry) == {"a/collision/0"}
    np.testing.assert_allclose(collision.bounds, [[-0.5, -0.5, 4.5], [0.5, 0.5, 5.5]], atol=CURVED_TOL * 0.5)


@pytest.mark.parametrize("mesh", ["broken.stl", "missing.stl"])
def test_an_unreadable_mesh_is_one_warning_naming_it_and_the_rest_is_in_the_scene(tmp_path: Path, mesh: str) -> None:
    robot = _two_links(tmp_path, mesh)
    with pytest.warns(UserWarning) as caught:
        scene = robot.scene([0.5])
    said = [str(w.message) for w in caught if mesh in str(w.message)]
    assert len(said) == 1 and "link 'b'" in said[0], [str(w.message) for w in caught]
    np.testing.assert_allclose(scene.bounds, [[-0.5, -1.0, -1.5], [10.5, 1.0, 1.5]], atol=FLOAT32_TOL)


def test_a_batch_is_refused() -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    with pytest.raises(kinfk.ConfigurationError, match="one configuration"):
        robot.scene(np.zeros((2, robot.dof)))


def _no_partials(folder: Path) -> None:
    assert not [p.name for p in folder.rglob("*") if ".kinfk-partial-" in p.name]


def test_cli_export_writes_the_scene_of_robot_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "posed.glb"
    assert main(["export", str(ROBOTS / "ur5.urdf"), "-q", "elbow_joint=90deg", "-o", str(out)]) == 0
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    expected = robot.scene(robot.configuration({"elbow_joint": np.pi / 2}))
    back = trimesh.load(out, force="scene", process=False)
    np.testing.assert_allclose(back.bounds, expected.bounds, atol=FLOAT32_TOL)
    assert set(back.graph.nodes_geometry) == set(expected.graph.nodes_geometry)
    _no_partials(tmp_path)


def test_cli_export_collision_and_a_mesh_warning(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot_file = _two_links(tmp_path).model.file
    assert main(["export", robot_file, "-o", str(tmp_path / "v.stl")]) == 0
    warned = [line for line in capsys.readouterr().err.splitlines() if "broken.stl" in line]
    assert len(warned) == 1 and warned[0].startswith("kinfk: warning: ")
    assert main(["export", robot_file, "--collision", "-o", str(tmp_path / "c.ply")]) == 0
    assert "broken.stl" not in capsys.readouterr().err
    back = trimesh.load(tmp_path / "c.ply", process=False)
    np.testing.assert_allclose(back.bounds, [[-0.5, -0.5, 4.5], [0.5, 0.5, 5.5]], atol=CURVED_TOL * 0.5)


def test_cli_trajectory_writes_one_file_per_row(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = ROBOTS / "ur5_configs.csv"
    pattern = tmp_path / "frames" / "ur5_%03d.obj"
    assert main(["export", str(ROBOTS / "ur5.urdf"), "--trajectory", str(configs), "-o", str(pattern)]) == 0
    rows = np.loadtxt(configs, delimiter=",", skiprows=1, ndmin=2)
    written = sorted((tmp_path / "frames").iterdir())
    assert [p.name for p in written] == [f"ur5_{k:03d}.obj" for k in range(len(rows))]
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    for q, path in zip(rows, written, strict=True):
        np.testing.assert_allclose(trimesh.load(path, force="mesh").bounds, robot.scene(q).bounds, atol=FLOAT32_TOL)


@pytest.mark.parametrize(
    ("args", "code", "says"),
    [
        (["-q", "elbow_joint=1", "-o", "{tmp}/posed.fbx"], 2, "cannot write '.fbx'"),
        (["-q", "elbw_joint=1", "-o", "{tmp}/posed.glb"], 2, "unknown joint 'elbw_joint'"),
        (["-o", "/proc/kinfk-export-test.glb"], 3, "/proc/kinfk-export-test.glb"),
        (["-o", "{tmp}/no/such/folder/posed.glb"], 2, "no such folder"),
        (["--trajectory", "{tmp}/bad.csv", "-o", "{tmp}/f/x_%d.glb"], 2, "bad.csv"),
        (["--trajectory", str(ROBOTS / "ur5_configs.csv"), "-o", "{tmp}/f/x.glb"], 2, "printf field"),
        (["--trajectory", str(ROBOTS / "ur5_configs.csv"), "-q", "elbow_joint=1", "-o", "{tmp}/x.glb"], 2, "cannot be combined"),
    ],
    ids=["extension", "unknown-joint", "unwritable", "no-folder", "bad-row", "no-pattern", "q-and-trajectory"],
)
def test_cli_errors_are_one_line_with_their_exit_code_and_leave_no_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], code: int, says: str
) -> None:
    (tmp_path / "bad.csv").write_text("elbow_joint\n0.5\nabc\n")
    argv = ["export", str(ROBOTS / "ur5.urdf"), *(a.replace("{tmp}", str(tmp_path)) for a in args)]
    assert main(argv) == code
    err = capsys.readouterr().err.splitlines()[-1] + "\n"
    assert one_line(err) and says in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["bad.csv"]  # nothing written, not even a frame


def test_export_in_a_real_process(tmp_path: Path) -> None:
    out = tmp_path / "posed.gltf"
    result = run_cli("export", str(ROBOTS / "floating_base.urdf"), "-o", str(out), "--floating", "base_joint=0,0,1,0,0,0")
    assert result.returncode == 0, result.stderr
    back = trimesh.load(out, force="scene")
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    (name,) = robot.floating_joints
    lifted = np.eye(4)
    lifted[2, 3] = 1.0
    np.testing.assert_allclose(back.bounds, robot.scene(np.zeros(robot.dof), floating={name: lifted}).bounds, atol=FLOAT32_TOL)
    help_text = run_cli("export", "--help").stdout
    assert "--trajectory" in help_text and "no glTF animations" in help_text
