"""The ``mesh-grasp`` subcommands, one module each.

Each module has ``run(args, argv, out, err) -> int``: it reads the parsed options, prints to
``out`` (results) and ``err`` (notes, warnings, the progress bar), writes its output files,
and returns an exit code or raises :class:`~graspqp.app.exits.CommandError`.
"""
