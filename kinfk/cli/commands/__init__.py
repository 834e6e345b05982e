"""One module per subcommand, each with ``add_parser(sub)`` and its ``run(args) -> int``; the
command line's :func:`kinfk.cli.main.main` imports only the module of the command being run."""
