"""``kinfk export``: the posed robot's meshes as a GLB, glTF, OBJ, STL or PLY file (through trimesh),
or one file per configuration of a trajectory."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ...errors import OutputError
from ...robot import Robot
from ...urdf.read_options import ReadOptions
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_OUTPUT, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note, plural
from ..options.configs import add_strict_columns_option, is_parquet, read_configs
from ..options.free_joints import FreeJoints, add_free_joint_options, free_joints, note_unset
from ..options.joint_values import LimitCheck, add_q_options, configuration
from ..options.robot_file import add_mesh_arguments, add_robot_arguments, load_robot, read_options
from ..output import atomic_output

FORMATS = (".glb", ".gltf", ".obj", ".stl", ".ply")  # kinfk.parts.export.FORMATS, without importing trimesh for --help

EPILOG = """\
examples:
  kinfk export robots/ur5.urdf -q elbow_joint=90deg -o posed.glb
  kinfk export robots/ur5.urdf -q shoulder_lift_joint=-45deg -o posed.obj --collision
  kinfk export panda -q panda_joint4=-2 -o panda.gltf
  kinfk export robots/floating_base.urdf --floating base_joint=0,0,0.5,0,0,90deg -o base.stl
  kinfk export robots/ur5.urdf --trajectory robots/ur5_configs.csv -o frames/ur5_%04d.glb
what is written: every link's visuals (--collision: collisions), boxes, cylinders, spheres, capsules
and mesh files with their scale and origin, placed at T_root_link @ T_link_visual in the root frame
(metres); one node per visual named LINK/visual/I (LINK/collision/I), I its place in the link.
Colours: the URDF material, or the mesh file's own (vertex, face or texture colours, sampled per
vertex as kinfk view draws them). .glb and .gltf (buffers embedded, one file) keep the nodes and
colours as materials; .obj and .ply hold one colour per vertex (no .mtl file); .stl has no colours.
A mesh file that cannot be found or read is one warning on stderr naming it; the rest is written.
Mesh files (and what they name: buffers, .mtl files, textures) are read only below the robot's own
tree (up to its .git or package.xml), its packages' folders and the --package, --package-dir and
--mesh-dir folders; one outside is a warning, not read (--trust-meshes reads any path).
A robot with nothing to draw (no visuals, or none that can be read) is bad usage; nothing is written.
--trajectory CONFIGS: a .csv with a header of joint names or a .npy of shape (N, dof), read as
kinfk pose --configs reads them, written as one file per configuration: -o holds a printf field for
the row number from 0 (frames/ur5_%04d.glb -> frames/ur5_0000.glb ...; the folder is created).
trimesh (5.x) writes no glTF animations, so there is no single animated GLB. Every row is read and
checked before the first file is written.
Each file is written as OUT.kinfk-partial-PID and renamed when complete: an error leaves none behind.
""" + exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    EXIT_OUTPUT,
    meanings={EXIT_USAGE: "bad usage (unknown joint, bad value or extension, missing file or folder, nothing to draw)"},
    stopped=True,
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "export",
        run,
        help="write the posed robot's meshes to a .glb, .gltf, .obj, .stl or .ply file",
        description="Write the robot's geometry posed at joint values q (joints not given sit at 0) to a mesh file.",
        epilog=EPILOG,
    )
    add_q_options(parser)
    add_free_joint_options(parser)
    add_robot_arguments(parser)
    add_mesh_arguments(parser)
    parser.add_argument(
        "-o", "--output", required=True, metavar="OUT",
        help="the file to write: .glb, .gltf, .obj, .stl or .ply; with --trajectory a pattern with a printf"
        " field for the row number, e.g. frames/posed_%%04d.glb",
    )  # fmt: skip
    parser.add_argument("--collision", action="store_true", help="the <collision> geometry instead of the <visual> one")
    parser.add_argument(
        "--trajectory", metavar="CONFIGS",
        help="one file per configuration of CONFIGS (.csv with a header of joint names, or .npy of shape (N, dof))",
    )  # fmt: skip
    add_strict_columns_option(parser, "not used")


def run(args: argparse.Namespace) -> int:
    if args.trajectory and is_parquet(args.trajectory):
        raise UsageError(f"--trajectory {args.trajectory}: expected a .csv or .npy file of configurations")
    if args.trajectory and args.q:
        raise UsageError("--trajectory and -q cannot be combined; put every joint value in the file")
    _format(args.output)  # before the robot is read
    options = read_options(args)
    robot = load_robot(args, options)
    free = free_joints(robot, args)
    _has_geometry(robot, args.collision)  # before any note: a robot with nothing to draw is one line
    if not args.trajectory:
        q = configuration(robot, args)
        _write(robot, args, q, free, options, args.output)
        note_unset(robot, free)  # after: when nothing can be drawn, the error is the only line
        return EXIT_OK
    source = read_configs(args.trajectory, robot, strict_columns=args.strict_columns, all_degrees=args.deg)
    limits = LimitCheck(robot, args.strict_limits)
    chunks = []
    for chunk in source:  # every row read and checked before the first file is written
        limits.check(chunk)
        chunks.append(chunk)
    limits.report()
    qs = np.concatenate(chunks) if chunks else np.zeros((0, robot.dof))
    if not len(qs):
        raise UsageError(f"--trajectory {args.trajectory}: no configurations in it")
    names = _frame_names(args.output, len(qs))
    note_unset(robot, free)
    folder = Path(names[0]).parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(str(folder), err.strerror or str(err)) from None
    for frame_q, name in zip(qs, names, strict=True):
        _write(robot, args, frame_q, free, options, name)
    note(f"wrote {plural(len(qs), 'file')}: {names[0]} .. {names[-1]}")
    return EXIT_OK


def _has_geometry(robot: Robot, collision: bool) -> None:
    """A usage error when no link of ``robot`` has a ``<visual>`` (``collision``: ``<collision>``)."""
    kind, other = ("collision", "visual") if collision else ("visual", "collision")
    if any(link.collisions if collision else link.visuals for link in robot.model.links):
        return
    has_other = any(link.visuals if collision else link.collisions for link in robot.model.links)
    hint = f"; it has <{other}> geometry: {'drop' if collision else 'add'} --collision" if has_other else ""
    raise UsageError(f"{robot.model.file}: nothing to export: robot '{robot.name}' has no <{kind}> geometry{hint}")


def _format(output: str) -> str:
    """The extension of ``output`` (a usage error unless trimesh writes it here)."""
    suffix = Path(output).suffix.lower()
    if suffix not in FORMATS:
        raise UsageError(f"-o {output}: cannot write '{suffix or 'no extension'}'; expected one of {', '.join(FORMATS)}")
    return suffix


def _frame_names(pattern: str, frames: int) -> list[str]:
    """``pattern % k`` for each row k of a trajectory: distinct names, or a usage error."""
    try:
        names = [pattern % k for k in range(frames)]
    except (TypeError, ValueError):
        names = []
    if len(set(names)) != frames or pattern in names:
        raise UsageError(f"-o {pattern}: expected a name with a printf field for the row number, e.g. frames/posed_%04d.glb")
    return names


def _write(robot: Robot, args: argparse.Namespace, q: object, free: FreeJoints, options: ReadOptions, name: str) -> None:
    """The scene at ``q`` written to ``name`` (through a partial file); mesh warnings on stderr."""
    from ...parts.export import posed_scene, scene_bytes  # trimesh: only when a scene is built

    warn: list[str] = []
    scene = posed_scene(robot, q, args.collision, floating=free.floating, planar=free.planar, options=options, warn=warn)
    if not scene.geometry:  # trimesh refuses an empty scene (or writes an empty .gltf, .obj)
        kind = "collision" if args.collision else "visual"
        raise UsageError(
            f"{robot.model.file}: nothing to export: no <{kind}> element of robot '{robot.name}' can be drawn"
            f" ({warn[0] if warn else 'no geometry'}{f'; and {len(warn) - 1} more' if len(warn) > 1 else ''}); nothing written"
        )
    for message in dict.fromkeys(warn):
        note(f"warning: {message}")
    data = scene_bytes(scene, _format(name))
    with atomic_output(name, binary=True) as handle:
        handle.write(data)
