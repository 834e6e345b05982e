"""xacro expansion, sandboxed: ``.xacro`` text -> URDF text, with the ``xacro`` package from PyPI.

- :mod:`.files`: :func:`~kinfk.urdf.xacro.files.expand`, the entry point, and ``$(find)`` through
  kinfk's package resolver;
- :mod:`.eval`: ``${...}`` and ``$(eval ...)`` evaluated over a whitelist, without Python's ``eval``;
- :mod:`.calls`: the functions an expression may call, bounded;
- :mod:`.document`: the documents an expansion reads, builds and writes, each bounded;
- :mod:`.reads`: which files an expansion read (:func:`~kinfk.urdf.xacro.reads.recording`), and
  how a sandboxed one reads them;
- :mod:`.budget`: what one expansion may spend (:class:`~kinfk.urdf.xacro.budget.Budget`).

Nothing is imported here, so that importing a constant of :mod:`.budget` (the checker's deadline)
loads neither the sandbox nor the ``xacro`` package, which only a ``.xacro`` file needs.
"""
