"""The experiment protocol's constants, in one place (``shared/PROTOCOL.md``).

The simulator, the scripted teacher, the scenario generators, the experiments and the reports all
read these values; results are only comparable while they hold. Units: millimetres, degrees
(left / counter-clockwise positive), one control step per decision.
"""

from __future__ import annotations

from typing import Final

# World
ROBOT_RADIUS_MM: Final = 150.0
OBSTACLE_RADIUS_MM: Final = 150.0
BALL_RADIUS_MM: Final = 50.0
WALK_STEP_MM: Final = 100.0
TURN_STEP_DEG: Final = 17.0

# Percepts. Obstacle distance is the gap: centre distance - (robot radius + obstacle radius).
PERCEPT_NAMES: Final = ("ball.distance", "ball.bearing", "obstacle.distance", "obstacle.bearing")
OBSTACLE_CLEARANCE_MM: Final = ROBOT_RADIUS_MM + OBSTACLE_RADIUS_MM  # 300
NO_OBSTACLE_DISTANCE_MM: Final = 5000.0
NO_OBSTACLE_BEARING_DEG: Final = 0.0

# Noise (experiment 4): distance * (1 + r N(0,1)) clipped at 0; bearing + r * 90 deg * N(0,1), wrapped.
NOISE_BEARING_SCALE_DEG: Final = 90.0
NOISE_RATIOS: Final = (0.0, 0.025, 0.05, 0.075, 0.10, 0.125, 0.15, 0.20)

# Goals and success
GO_TO_BALL_DISTANCE_MM: Final = 300.0
GO_TO_BALL_BEARING_DEG: Final = 20.0
AVOID_OBSTACLE_DISTANCE_MM: Final = 500.0
STEP_LIMITS: Final = {"exp1": 150, "exp2": 40, "exp3": 300, "exp4": 150}

# The scripted teacher
TEACHER_TOLERANCE_DEG: Final = (9.0, 20.0)  # per-episode heading tolerance t ~ U(9, 20)
TEACHER_LATE_REACTION_PROBABILITY: Final = 0.15  # repeat the previous action
TEACHER_SLIP_PROBABILITY: Final = 0.05  # a uniformly random other action
TEACHER_AVOID_DISTANCE_MM: Final = 500.0  # turn away while obstacle.distance <= this ...
TEACHER_AVOID_BEARING_DEG: Final = 70.0  # ... and |obstacle.bearing| < this
TEACHER_DEAD_AHEAD_DEG: Final = 3.0  # |bearing| < this: turn toward the side of the ball
TEACHER_COMBINE_MAX_BEARING_DEG: Final = 60.0  # two resources: walk + turn when t < |bearing| < 60

# The person teacher: the scripted teacher deciding on the percepts of d steps before, d drawn once
# per demonstration uniformly from these (0.2-0.4 s at the quickstart's 5 Hz).
PERSON_REACTION_STEPS: Final = (1, 2)

# Experiment 1: go to ball
EXP1_TRAIN_ROBOT_X_MM: Final = -100.0
EXP1_TRAIN_ROBOT_Y_MM: Final = (-2000.0, 2000.0)
EXP1_TRAIN_HEADING_DEG: Final = (-90.0, 90.0)
EXP1_TRAIN_BALLS_MM: Final = ((1500.0, 1500.0), (2000.0, 0.0), (1500.0, -1500.0))
EXP1_TRAIN_POSES: Final = 120  # 360 demonstrations, the three balls interleaved
EXP1_TEST_ROBOT_X_MM: Final = (-1000.0, 100.0)
EXP1_TEST_ROBOT_Y_MM: Final = (-2000.0, 2000.0)
EXP1_TEST_HEADING_DEG: Final = (-90.0, 90.0)
EXP1_TEST_BALL_X_MM: Final = (750.0, 2500.0)
EXP1_TEST_BALL_Y_MM: Final = (750.0, 2500.0)
EXP1_DEMONSTRATION_COUNTS: Final = tuple(range(30, 361, 30))
EXP1_TABLE_COUNTS: Final = (90, 180, 270, 360)

# Experiment 2: avoid obstacle
EXP2_OBSTACLE_MM: Final = (0.0, 0.0)
EXP2_BALL_MM: Final = (3000.0, 0.0)
EXP2_GAP_MM: Final = (150.0, 450.0)  # robot at x = -(d + 300), y = 0
EXP2_HEADING_DEG: Final = (-45.0, 45.0)  # relative to the direction to the obstacle
EXP2_TRAIN_DEMONSTRATIONS: Final = 400

# Experiment 3: both goals
EXP3_OBSTACLE_COUNTS: Final = (6, 8, 10)
EXP3_OBSTACLE_Y_MM: Final = (-3000.0, 3000.0)
EXP3_OBSTACLE_X_MARGIN_MM: Final = 300.0  # x ~ U(robot x + 300, ball x - 300)
EXP3_SURFACE_CLEARANCE_MM: Final = 200.0  # from the robot's and the ball's surface
EXP3_SITUATIONS: Final = 300
EXP3_IMPORTANCE: Final = {"avoid_obstacle": 1.0, "go_to_ball": 0.6}

# Test sets
TEST_SITUATIONS: Final = 100
TEST_SITUATIONS_EXTENDED: Final = 500
MIN_TRAINING_SEEDS: Final = 3

# The paper's numbers (section 4), for the reports.
PAPER_EXP1_COMPETENCES: Final = {90: (3, 138), 180: (14, 175), 270: (23, 193), 360: (33, 213)}
PAPER_EXP1_SUCCESS_FAYYAD_IRANI: Final = {
    90: (0.39, 0.39),
    180: (0.48, 0.31),
    270: (0.21, 0.31),
    360: (0.23, 0.35),
}
PAPER_EXP1_SUCCESS_EXPERT: Final = {90: (0.48, 0.10), 180: (0.76, 0.16), 270: (0.85, 0.21), 360: (0.77, 0.28)}
PAPER_EXP3_SUCCESS: Final = {6: (0.46, 0.59), 8: (0.40, 0.52), 10: (0.31, 0.53)}
PAPER_EXP4_EBN_AT_15_PERCENT: Final = 0.70

# The Extended Behavior Network's parameters Pi of the paper (section 4).
PAPER_PARAMETERS: Final = {"beta": 0.5, "gamma": 0.9, "delta": 0.8, "theta": 0.6, "theta_decay": 0.9}

# Not part of the paper's protocol: the sim-time length of one step over ROS and in bags.
STEP_PERIOD_S: Final = 0.1

# What PROTOCOL.md reports of an independent implementation of the teacher's rules (references for
# `ebn experiment teacher`, not targets): success on each test set, and a straight-to-the-ball
# walker's success among experiment 3's obstacles (a check of the placement).
PROTOCOL_TEACHER_SUCCESS: Final = {"exp1": (1.0, 1.0), "exp2": (0.99, 0.99), "exp3": (0.29, 0.46)}
PROTOCOL_TEACHER_EXP1_MEAN_STEPS: Final = 36.0
# PROTOCOL.md's calibration of the person teacher (an independent implementation, exp1's test
# distribution, 500 situations): success and mean steps of the teacher answering d steps late.
PROTOCOL_PERSON_TEACHER_EXP1_SUCCESS: Final = {0: 1.0, 1: 1.0, 2: 0.898, 3: 0.61, 4: 0.15}
PROTOCOL_PERSON_TEACHER_EXP1_MEAN_STEPS: Final = {0: 33.0, 1: 53.0, 2: 89.0}
PROTOCOL_WALKER_SUCCESS_EXP3: Final = {6: 0.42, 8: 0.31, 10: 0.23}
