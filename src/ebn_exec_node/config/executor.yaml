# Parameters of `ros2 run ebn_exec_node executor`. Pi = (beta, gamma, delta, theta, Theta) and p
# come from the network file unless set here.
executor:
  ros__parameters:
    network_files: [networks/go_to_ball.yaml]
    # importance: [avoid_obstacle=1.0, go_to_ball=0.6]   # with several networks
    # Pi and p default to the network file's own (the paper's below for a learned network; ebn
    # combine --tuning exp3 writes beta 0.8); set one here to override the file's.
    # beta: 0.5
    # gamma: 0.9
    # delta: 0.8
    # theta: 0.6
    # theta_decay: 0.9
    # p: 0.5
    resources: 0            # 1 | 2 to insist; 0: whatever the network uses
    rate: 10.0              # control rate (Hz)
    timeout: 0.3            # seconds without percepts before the robot is stopped
    status: true
    status_rate: 0.0        # most /ebn/status messages a second (0: after every tick)
    realtime_priority: 0    # 1-99: SCHED_FIFO for the control loop (needs CAP_SYS_NICE)
