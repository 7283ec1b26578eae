"""Benchmarks behind ``ebn bench``: one module per subject (engine, sim, learn), each with
``add_arguments(parser)`` and ``run(args) -> int``.

Layer 8 (uses every layer below; only ``cli`` is above).
"""
