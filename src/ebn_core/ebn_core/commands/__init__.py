"""One module per ``ebn`` subcommand: ``add_arguments(parser)`` and ``run(args) -> int``.

Layer 8 (uses every layer below; only ``cli`` is above).
"""
