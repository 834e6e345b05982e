"""``kinfk expand``: write the URDF kinfk reads (a xacro file after its sandboxed expansion), for
tools that cannot read xacro; ``--absolute-mesh-paths`` makes its mesh names absolute ``file://``
URIs (:mod:`kinfk.urdf.expanded`) for tools that resolve no ``package://``.

The output is the text ``kinfk.load`` parses, byte for byte (xacro's comments and layout, and so
the line numbers kinfk's messages give as ``FILE#expanded:LINE``); only the mesh names change.
The robot is not validated: a file with errors is written as it is, for ``kinfk check`` to report.
"""

from __future__ import annotations

import argparse

from ...urdf.expanded import MeshPathError, absolute_mesh_paths
from ...urdf.reader import read_robot_file
from ...urdf.safexml import read_xml
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_OUTPUT, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note
from ..options.robot_file import STDIN, STDIN_LABEL, add_mesh_arguments, add_robot_arguments, read_options, read_stdin, robot_file
from ..output import atomic_output

EPILOG = f"""\
What is written: a .xacro FILE (or any FILE with --xacro) expanded exactly as every kinfk command
expands it (no code runs, files are read only below FILE's folder or package and the package
folders, $(env NAME) only with --xacro-env NAME; --trust-xacro lifts that); a URDF FILE is copied
as it is, or with --absolute-mesh-paths only its mesh names change. Comments and formatting stay
as xacro writes them, so kinfk.load(OUT) is kinfk.load(FILE), and line N of OUT is what kinfk's
messages call FILE#expanded:N. The robot itself is not checked (kinfk check FILE does that).
Relative mesh names stay relative, now to OUT's folder: write OUT next to FILE, or use
--absolute-mesh-paths.
--absolute-mesh-paths: every <mesh filename> and <texture filename> written as package://NAME/...
or as a relative path becomes the file:///... URI of the file kinfk check and the viewer resolve it
to (--package, --package-dir, the folder above FILE, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH,
installed packages), for tools that resolve no package:// (pinocchio without package_dirs,
pybullet). Names already absolute are left as written. Refused, naming the line and element
(FILE#expanded:LINE for xacro): a name outside the folders kinfk reads meshes from (FILE's own
tree, up to its .git or package.xml; the package folder the name resolved to; a --package,
--package-dir or --mesh-dir folder; no hidden file or folder; said before the file is looked for,
and --trust-meshes lifts it), a package found nowhere and a file that does not exist. View or
export OUT elsewhere with --mesh-dir (the folder of FILE's meshes) or --trust-meshes: its meshes
are outside OUT's own tree.
--keep-unresolved makes each of these a warning on stderr and leaves the name as written.
Output: -o OUT writes OUT whole or not at all (a failure leaves no partial file); no -o, or -o -,
writes to stdout.
examples:
  kinfk expand robot.urdf.xacro -o robot.urdf
  kinfk expand robot.urdf.xacro prefix:=left_ --package my_robot=src/my_robot -o left.urdf
  kinfk expand robot.urdf.xacro --absolute-mesh-paths -o /tmp/robot.urdf
  kinfk expand robot.urdf --absolute-mesh-paths --keep-unresolved > robot_abs.urdf
  xacro robot.urdf.xacro | kinfk expand - --absolute-mesh-paths
{exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE, EXIT_OUTPUT, meanings={EXIT_BAD_ROBOT: "xacro cannot expand FILE or refuses it, or a mesh name cannot be made absolute"})}"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "expand",
        run,
        help="write the URDF kinfk reads after xacro (mesh paths absolute on request)",
        description="Write the URDF kinfk reads: a xacro file expanded in kinfk's sandbox, a URDF file as it is; "
        "--absolute-mesh-paths makes package:// and relative mesh names absolute file:// URIs.",
        epilog=EPILOG,
    )
    add_robot_arguments(parser)
    add_mesh_arguments(parser)
    parser.add_argument("-o", "--output", metavar="OUT", help="the URDF file to write ('-', or no -o: stdout)")
    parser.add_argument(
        "--absolute-mesh-paths",
        action="store_true",
        help="write each package:// or relative <mesh>/<texture> filename as the absolute file:// URI it resolves to",
    )
    parser.add_argument(
        "--keep-unresolved",
        action="store_true",
        help="with --absolute-mesh-paths: a name that cannot be resolved (or is outside the allowed folders) is a "
        "warning and left as written, not an error",
    )


def run(args: argparse.Namespace) -> int:
    if args.keep_unresolved and not args.absolute_mesh_paths:
        raise UsageError("--keep-unresolved: only with --absolute-mesh-paths")
    options = read_options(args)  # a --package-dir or --mesh-dir that is no folder: before any work
    stdin = args.file == STDIN
    file = STDIN_LABEL if stdin else robot_file(args.file, options)
    if args.xacro_arg and not options.expands(file):
        names = ", ".join(dict.fromkeys(item.partition(":=")[0] for item in args.xacro_arg))
        note(f"{file} is read as URDF, not expanded with xacro: its xacro arguments are not used ({names}); --xacro expands it")
    where = options.search()  # one crawl for the $(find)s and the mesh paths
    text = read_robot_file(file, options, where, data=read_stdin() if stdin else None)
    data, label = text.data, text.label  # the URDF written out (its source map is for findings)
    if not args.absolute_mesh_paths:  # (which reads it itself) what kinfk cannot read is refused, not copied
        read_xml(data, label)  # URDFSyntaxError: not XML, or a <!DOCTYPE> (a SYSTEM file:///etc/passwd)
    else:
        try:
            rewritten = absolute_mesh_paths(data, file, label, where, access=options.mesh_access, keep=args.keep_unresolved)
        except MeshPathError as err:
            note(str(err))
            return EXIT_BAD_ROBOT
        for kept in rewritten.kept:
            note(f"warning: {kept}; left as written")
        data = rewritten.text
    with atomic_output(None if args.output in (None, "-") else args.output, binary=True) as handle:
        handle.write(data)
    return EXIT_OK
