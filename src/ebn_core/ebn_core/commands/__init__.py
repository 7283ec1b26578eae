"""One module per ``ebn`` subcommand: ``add_arguments(parser)`` and ``run(args) -> int``."""
