"""The public API: what ``kinfk/__init__.py`` exports, what ``import kinfk`` costs, what ships."""

from __future__ import annotations

import ast
import inspect
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinfk

from conftest import REPO

INIT = REPO / "kinfk" / "__init__.py"
HEAVY = ("meshcat", "trimesh", "xacro", "kinfk.view", "kinfk.cli", "kinfk.check")  # none needed to load and solve


def _fresh(code: str) -> dict[str, object]:
    """Run ``code`` in a new interpreter (nothing imported yet) and return the JSON it prints last."""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.splitlines()[-1])


def _reexports() -> set[str]:
    """The names kinfk/__init__.py binds with ``from .x import Y as Y`` at module level."""
    tree = ast.parse(INIT.read_text())
    return {
        alias.asname
        for node in tree.body
        if isinstance(node, ast.ImportFrom) and node.level == 1
        for alias in node.names
        if alias.asname == alias.name
    }


def test_import_kinfk_loads_no_viewer_cli_xacro_or_report_code() -> None:
    loaded = _fresh(f"import json, sys, kinfk; print(json.dumps([m for m in {list(HEAVY)!r} if m in sys.modules]))")
    assert loaded == []


def test_star_import_loads_no_viewer() -> None:
    loaded = _fresh(
        "import json, sys\nfrom kinfk import *\nprint(json.dumps([m for m in ('meshcat', 'trimesh', 'kinfk.view') if m in sys.modules]))"
    )
    assert loaded == []


def test_the_viewer_is_reachable_from_import_kinfk_alone() -> None:
    found = _fresh(
        "import inspect, json, sys\n"
        "import kinfk\n"
        "before = 'meshcat' in sys.modules\n"
        "viewer = kinfk.view.Viewer\n"
        "from kinfk.view.viewer import Viewer\n"
        "print(json.dumps([before, viewer is Viewer, inspect.isclass(viewer), 'view' in dir(kinfk)]))"
    )
    assert found == [False, True, True, True]


def test_check_file_is_the_engine_s() -> None:
    from kinfk.check.engine import check_file

    assert kinfk.check_file is check_file
    assert kinfk.check.check_file is check_file


def test_an_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'Viewer'"):
        kinfk.Viewer  # noqa: B018  (the viewer is kinfk.view.Viewer)


def test_every_name_in_all_exists_and_all_matches_the_reexports() -> None:
    missing = [name for name in kinfk.__all__ if not hasattr(kinfk, name)]
    assert not missing
    assert len(set(kinfk.__all__)) == len(kinfk.__all__)
    assert set(kinfk.__all__) == _reexports() | {"check_file"}  # check_file: imported on first use
    assert isinstance(kinfk.__version__, str)


@pytest.mark.parametrize(
    "name",
    ["load", "load_string", "find_robot", "check_file", "Robot", "Poses", "KinfkError", "InvalidRobotError", "UnknownNameError"],
)
def test_what_users_reach_for_is_exported(name: str) -> None:
    assert name in kinfk.__all__


def test_the_model_values_on_a_robot_are_exported() -> None:
    """Every type a user meets walking ``robot.model`` / ``robot.links`` can be named as ``kinfk.X``."""
    robot = kinfk.load(REPO / "robots" / "floating_base.urdf")
    seen = {type(robot.model), type(robot.joints[0]), *(type(j.limit) for j in robot.joints if j.limit)}
    for link in robot.model.links:
        seen |= {type(link), *(type(v.material) for v in link.visuals if v.material is not None)}
        seen |= {type(v) for v in (*link.visuals, *link.collisions, link.inertial) if v is not None}
        seen |= {type(v.geometry) for v in (*link.visuals, *link.collisions)}
    gripper = kinfk.load(REPO / "robots" / "gripper.urdf")
    seen |= {type(m) for m in gripper.model.mimic_of.values()} | {type(m) for m in gripper.model.materials.values()}
    seen |= {type(gripper.joints[0].motion), type(robot.fk([0.0] * robot.dof))}
    seen |= {type(f) for f in robot.findings} | {type(f.location) for f in robot.findings}
    names = {"Joint", "Limit", "Link", "Mimic", "Motion", "RobotModel", "Visual", "Collision", "Geometry", "Inertial"}
    assert {t.__name__ for t in seen} >= names | {"Material", "Poses", "Finding", "Location"}
    for t in seen:
        assert getattr(kinfk, t.__name__) is t, t


def test_errors_share_one_root_and_the_cli_usage_error_stays_out() -> None:
    errors = [getattr(kinfk, name) for name in kinfk.__all__ if name.endswith("Error")]
    assert len(errors) >= 8 and all(issubclass(e, kinfk.KinfkError) for e in errors)
    assert not hasattr(kinfk, "UsageError")  # a command-line notion (kinfk.cli), not the library's


@pytest.mark.parametrize(
    "function",
    [
        kinfk.load,
        kinfk.load_string,
        kinfk.from_yourdfpy,
        kinfk.find_robot,
        kinfk.check_file,
        kinfk.Robot.fk,
        kinfk.Robot.pose,
        kinfk.Robot.transform,
        kinfk.Robot.joint,
        kinfk.Robot.link,
    ],
    ids=lambda f: f.__qualname__,
)
def test_public_functions_have_args_returns_raises(function: object) -> None:
    doc = inspect.getdoc(function) or ""
    assert all(f"\n{section}:\n" in doc for section in ("Args", "Returns", "Raises")), doc


def test_the_built_package_holds_every_module_py_typed_and_the_stub(tmp_path: Path) -> None:
    """setuptools' build_py, the step that fills a wheel with the package's files (the wheel adds
    the compiled kernel and the metadata), run on a copy of the tree: every module of every
    subpackage, ``py.typed`` (PEP 561) and the kernel's ``.pyi`` stub must be in it."""
    source = tmp_path / "source"
    shutil.copytree(REPO / "kinfk", source / "kinfk", ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.c"))
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy(REPO / name, source / name)
    result = subprocess.run(
        [sys.executable, "setup.py", "-q", "build_py", "--build-lib", str(tmp_path / "lib")],
        capture_output=True,
        text=True,
        cwd=source,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    built = {p.relative_to(tmp_path / "lib").as_posix() for p in (tmp_path / "lib").rglob("*") if p.is_file()}
    modules = {p.relative_to(REPO).as_posix() for p in (REPO / "kinfk").rglob("*.py")}
    assert modules - built == set()
    assert {f"kinfk/{sub}/__init__.py" for sub in ("urdf", "check", "view", "cli")} <= built
    headers = {p.name for p in (REPO / "kinfk" / "solver").glob("*.h")}  # every header the kernel's C includes
    assert {"_kernel.h", "_kernel_solve.h", "_kernel_trig.h", "_kernel_ik.h"} <= headers
    kernel = {f"kinfk/solver/{name}" for name in ("_kernel.pyi", "_kernel.pyx", "_kernel.pxd", *headers)}
    assert {"kinfk/py.typed", *kernel} <= built


def test_the_kernel_stub_types_the_compiled_module_with_the_one_kind() -> None:
    """_kernel.pyi types the compiled module for mypy: its Kind is kinfk.solver.protocol's (defined
    once, for both kernels), the very class the .so re-exports."""
    _kernel = pytest.importorskip("kinfk.solver._kernel", reason="installed without the compiled kernel")
    from kinfk.solver import protocol

    stub = ast.parse((REPO / "kinfk" / "solver" / "_kernel.pyi").read_text())
    imported = {(node.module, alias.name) for node in stub.body if isinstance(node, ast.ImportFrom) for alias in node.names}
    assert ("protocol", "Kind") in imported
    assert not any(isinstance(node, ast.ClassDef) and node.name == "Kind" for node in stub.body)
    assert _kernel.Kind is protocol.Kind


def test_the_public_type_aliases_annotate_what_the_api_takes_and_returns() -> None:
    """kinfk.typing's aliases are the types of fk's q and of a pose (users annotate with them)."""
    import typing

    import kinfk.typing as kt

    assert set(kt.__all__) == {"Array", "ArrayLike", "Configuration", "FreeValues"}
    assert typing.get_args(kt.Array)[1] == np.dtype[np.float64]
    assert typing.get_args(kt.FreeValues)[-1] is type(None)
    robot = kinfk.load_string(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>'
    )
    q: kt.Configuration = {"j": 0.5}
    pose: kt.Array = robot.fk(q)["b"]
    assert pose.dtype == np.float64 and pose.shape == (4, 4)
