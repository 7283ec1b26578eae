# Parameters of `ros2 run ebn_sim_node sim --ros-args --params-file config/sim.yaml` (`sim --help` lists all).
sim:
  ros__parameters:
    experiment: exp1        # exp1 | exp2 | exp3 | exp4
    split: test             # train | test
    scenario_seed: -1       # -1: the protocol's fixed seed of the set
    obstacles: 0            # exp3: 6 | 8 | 10 (0: 10)
    episode_index: 0        # first situation
    episodes: 0             # 0: to the end of the set
    noise: 0.0              # perception noise ratio r
    noise_seed: 0
    resources: 1            # 1 | 2
    stepping: lockstep      # lockstep | realtime
    rate: 10.0              # realtime: steps per second
    command_timeout: 0.5    # realtime: seconds a command is held
    resend_period: 0.5      # lockstep: resend a step after this many seconds without an answer
    autostart: true
    start_delay: 0.5        # autostart: seconds after a controller appeared
    autoadvance: true
    exit_when_done: false
    markers: true
    scan: false             # true: /scan, a LaserScan of the obstacles in base_link
    motion: commands        # commands: walk and turns | twist: the Twist itself (strafing, backing up)
    results_file: ""
    hold_first_step: false  # realtime: a situation waits at its first step for a command that moves
    realtime_priority: 0    # 1-99: SCHED_FIFO (needs CAP_SYS_NICE)
