"""Programs over ROS that are not nodes: ``ebn play``, ``ebn bench ros``, the soak run.

``play`` and ``bench`` are registered with the ``ebn`` command by setup.py's entry points (groups
``ebn.commands`` and ``ebn.benchmarks``, see :mod:`ebn_core.plugins`): each provides
``add_arguments(parser)`` and ``run(args) -> int``, and its docstring's first line is its help.
"""
