"""ebn_ros: the ROS 2 layer the project's nodes share; it has no nodes of its own.

- :mod:`ebn_ros.runtime`: one parameter table per node (descriptors, checks, ``--help``), the
  command line, the main loop and its clean shutdown on SIGINT/SIGTERM.
- :mod:`ebn_ros.conversions`: messages <-> ebn_core values used by several nodes.
- :mod:`ebn_ros.qos`: the topics' QoS profiles.
- :mod:`ebn_ros.pairing`: the two percept messages of a step, paired by stamp.
- :mod:`ebn_ros.latency`: the one percept -> /cmd_vel latency probe (bench ros, soak).
- :mod:`ebn_ros.programs`: ``ebn play``, ``ebn bench ros`` and the soak run, registered with the
  ``ebn`` command through the entry-point groups ``ebn.commands`` and ``ebn.benchmarks``.

Starting node processes, waiting for them and stopping them is :mod:`ebn_core.io.processes` (no
rclpy there, so ``ebn demo`` in the core can use it too).
"""
