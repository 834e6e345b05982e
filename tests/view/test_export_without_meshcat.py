"""Robot.scene and ``kinfk export`` where meshcat is not installed (issue 24 item 4).

The tests run a child Python in a venv of their own that has every distribution of the project's
venv but meshcat: the venv is made without pip (no network) and each entry of the project's
site-packages except meshcat's is linked into its site-packages, so what the child imports is
what an install without meshcat holds. The node transforms of the scene the child builds, and of
the GLB it writes, are checked against yourdfpy's link poses composed with yourdfpy's own reading
of each ``<visual>``/``<collision>`` origin; the mesh's vertices against the STL written here, and
the colours against the URDF text.
"""

from __future__ import annotations

import json
import subprocess
import sys
import sysconfig
from pathlib import Path

import mesh_writers as w
import numpy as np
import pytest
import trimesh

from conftest import FLOAT32_TOL, ORACLE_TOL, REPO, SEED

yourdfpy = pytest.importorskip("yourdfpy")

MESH_SCALE = (0.5, 0.25, 2.0)
BOX_RGBA = (0.2, 0.4, 0.6, 1.0)

SCENE = """
import json
import sys

import kinfk

robot = kinfk.load(sys.argv[1])
scene = robot.scene(json.loads(sys.argv[2]), sys.argv[3] == "collision")
nodes = {node: scene.graph[node][0].tolist() for node in scene.graph.nodes_geometry}
loaded = sorted(m for m in sys.modules if m.split(".")[0] == "meshcat")
print(json.dumps({"nodes": nodes, "meshcat_modules": loaded}))
"""

CLI = """
import runpy
import sys

sys.argv = ["kinfk", *sys.argv[1:]]
runpy.run_module("kinfk", run_name="__main__", alter_sys=True)
"""


def _urdf(folder: Path) -> Path:
    """A three-link chain: a box, a cylinder, a sphere and a scaled STL cube, each at an origin of
    its own, behind a revolute joint (turned origin, tilted axis) and a prismatic one."""
    (folder / "meshes").mkdir()
    w.stl_binary(folder / "meshes" / "cube.stl", w.cube_triangles())
    sx, sy, sz = MESH_SCALE
    text = f"""<robot name="chain">
  <material name="blue"><color rgba="{" ".join(str(c) for c in BOX_RGBA)}"/></material>
  <link name="base">
    <visual><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.1"/><geometry><box size="0.1 0.2 0.3"/></geometry>
      <material name="blue"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <visual><origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></visual>
    <visual><origin xyz="0.05 0.02 0.4" rpy="0.7 0.1 -1.2"/><geometry><mesh filename="meshes/cube.stl" scale="{sx} {sy} {sz}"/></geometry></visual>
    <collision><origin xyz="0 0.1 0.2" rpy="0 0.4 0"/><geometry><cylinder radius="0.06" length="0.4"/></geometry></collision>
  </link>
  <link name="tip">
    <visual><origin xyz="0 0 0.1"/><geometry><sphere radius="0.04"/></geometry></visual>
    <collision><origin xyz="0.01 0 0.1" rpy="0.2 0.3 0.4"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.4" rpy="0.1 0.2 0.3"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="upper"/><child link="tip"/>
    <origin xyz="0.02 0 0.5" rpy="0 -0.3 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.3" effort="1" velocity="1"/>
  </joint>
</robot>
"""
    path = folder / "chain.urdf"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def python(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The python of a venv holding the project venv's distributions, meshcat's left out."""
    here = Path(sysconfig.get_paths()["purelib"])
    if sys.prefix == sys.base_prefix:
        pytest.skip("the suite runs outside a venv: no site-packages of its own to copy")
    venv = tmp_path_factory.mktemp("no_meshcat") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    child = venv / "bin" / "python"
    target = Path(subprocess.run(
        [str(child), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True, text=True, check=True, timeout=60,
    ).stdout.strip())  # fmt: skip
    for entry in here.iterdir():
        if entry.name.lower().startswith("meshcat"):  # the package and its .dist-info
            continue
        (target / entry.name).symlink_to(entry)
    return str(child)


def _child(python: str, code: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``code`` run in a fresh interpreter of the venv without meshcat, from the repository root
    (so the kinfk under test is the one imported)."""
    return subprocess.run([python, "-c", code, *args], capture_output=True, text=True, cwd=REPO, timeout=300)


def _expected(urdf: Path, q: dict[str, float], collision: bool) -> dict[str, np.ndarray]:
    """Node name -> T_root_link @ T_link_element from yourdfpy: its forward kinematics and its own
    reading of each element's origin (identity when there is none)."""
    model = yourdfpy.URDF.load(str(urdf), build_scene_graph=True, load_meshes=False)
    model.update_cfg(q)
    kind = "collision" if collision else "visual"
    out = {}
    for link in model.robot.links:
        T_root_link = model.get_transform(link.name, model.base_link)
        for i, element in enumerate(link.collisions if collision else link.visuals):
            T_link_element = np.eye(4) if element.origin is None else np.asarray(element.origin, dtype=float)
            out[f"{link.name}/{kind}/{i}"] = T_root_link @ T_link_element
    return out


def _configurations() -> list[dict[str, float]]:
    rng = np.random.default_rng(SEED)
    return [{"shoulder": 0.0, "slide": 0.0}] + [
        {"shoulder": float(rng.uniform(-2, 2)), "slide": float(rng.uniform(-0.2, 0.3))} for _ in range(2)
    ]


def test_the_venv_has_no_meshcat_and_everything_else(python: str) -> None:
    # without this, the tests below would prove nothing: meshcat is not installed there, the rest is
    result = _child(python, "import importlib.metadata as m; m.distribution('meshcat')")
    assert result.returncode != 0 and "PackageNotFoundError" in result.stderr
    result = _child(python, "import kinfk.view")
    assert result.returncode != 0 and "ModuleNotFoundError: No module named 'meshcat'" in result.stderr
    result = _child(python, "import importlib.metadata as m; print(m.version('trimesh'), m.version('numpy'))")
    assert result.returncode == 0 and len(result.stdout.split()) == 2, result.stderr


@pytest.mark.parametrize("collision", [False, True], ids=["visual", "collision"])
def test_robot_scene_without_meshcat_places_each_element_where_yourdfpy_does(
    python: str, tmp_path: Path, collision: bool
) -> None:
    urdf = _urdf(tmp_path)
    for q in _configurations():
        result = _child(python, SCENE, str(urdf), json.dumps(q), "collision" if collision else "visual")
        assert result.returncode == 0, result.stderr
        report = json.loads(result.stdout)
        assert report["meshcat_modules"] == []
        expected = _expected(urdf, q, collision)
        assert set(report["nodes"]) == set(expected) and len(expected) == (3 if collision else 4)
        for node, T in expected.items():
            np.testing.assert_allclose(report["nodes"][node], T, atol=ORACLE_TOL, err_msg=f"{node} at {q}")


def test_cli_export_without_meshcat_writes_the_posed_glb(python: str, tmp_path: Path) -> None:
    urdf = _urdf(tmp_path)
    q = _configurations()[1]
    out = tmp_path / "posed.glb"
    args = ["export", str(urdf), *(f"-q{name}={value!r}" for name, value in q.items()), "-o", str(out)]
    result = _child(python, CLI, *args)
    assert result.returncode == 0, result.stderr
    assert "meshcat" not in result.stderr
    back = trimesh.load(out, force="scene", process=False)
    expected = _expected(urdf, q, collision=False)
    assert set(back.graph.nodes_geometry) == set(expected)
    for node, T in expected.items():
        np.testing.assert_allclose(back.graph[node][0], T, atol=FLOAT32_TOL, err_msg=node)
    # the mesh: the STL's own corners times the URDF's scale, in the mesh's frame
    mesh = back.geometry[back.graph["upper/visual/1"][1]]
    corners = np.unique(w.cube_triangles().reshape(-1, 3), axis=0) * MESH_SCALE
    np.testing.assert_allclose(np.unique(np.asarray(mesh.vertices), axis=0), corners, atol=FLOAT32_TOL)
    # the box: the URDF material's colour, 8 bits a channel
    box = back.geometry[back.graph["base/visual/0"][1]]
    np.testing.assert_allclose(np.asarray(box.visual.material.baseColorFactor) / 255, BOX_RGBA, atol=0.5 / 255)
