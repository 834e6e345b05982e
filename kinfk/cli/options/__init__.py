"""The options several subcommands share, each read from argparse into kinfk's values once:
the robot FILE and how to read it (:mod:`.robot_file`), joint values (``-q``, ``--deg``,
``--strict-limits``: :mod:`.joint_values`), free joints (``--floating``, ``--planar``:
:mod:`.free_joints`), the orientation written (``--quat``: :mod:`.orientation`) and batch files
(``--configs``, ``--trajectory``: :mod:`.configs`, read by :func:`kinfk.data.read_configs`)."""
