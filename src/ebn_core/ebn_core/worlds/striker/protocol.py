"""The striker protocol's constants, in one place (``shared/PROTOCOL_STRIKER.md``).

Fixed before anything was measured; never changed to improve a number. SI units inside the
physics (metres, seconds, radians), the project's units at the percepts and in the records
(millimetres, degrees). Where the protocol is silent the choice made is marked "(ours)" and
documented in ``docs/striker.md``.
"""

from __future__ import annotations

import math
from typing import Final

# Field and goals (metres; origin at the field's centre, x toward the attacked goal).
FIELD_HALF_LENGTH_M: Final = 4.5
FIELD_HALF_WIDTH_M: Final = 3.0
GOAL_LINE_X_M: Final = 4.5
GOAL_POST_Y_M: Final = 0.75
GOAL_POST_RADIUS_M: Final = 0.05
GOAL_DEPTH_M: Final = 0.5
GOAL_SCORE_HALF_WIDTH_M: Final = 0.70  # success: the ball's centre crosses x = 4.5 with |y| < 0.70
GOAL_CENTRE_M: Final = (4.75, 0.0)  # the percepts' goal: 0.25 m behind the mouth

# Bodies
BALL_RADIUS_M: Final = 0.05
BALL_MASS_KG: Final = 0.045
ROBOT_RADIUS_M: Final = 0.15
ROBOT_HEIGHT_M: Final = 0.3
ROBOT_MASS_KG: Final = 5.0
OBSTACLE_RADIUS_M: Final = 0.15
OBSTACLE_CLEARANCE_M: Final = ROBOT_RADIUS_M + OBSTACLE_RADIUS_M  # the obstacle gap is centre distance - this
MAX_OBSTACLES: Final = 5  # geoms in the model file (experiment 6 uses 3 or 5)
BALL_STOP_DISTANCE_M: Final = (2.5, 3.5)  # a ball rolling at 1.0 m/s stops within this
ACTUATOR_RISE_TIME_S: Final = 0.2  # the velocity servos reach 90 % of a command within this

# Actions: walk = 0.3 m/s forward; turn_left / turn_right = +-60 deg/s.
WALK_SPEED_M_S: Final = 0.3
TURN_RATE_DEG_S: Final = 60.0
TURN_RATE_RAD_S: Final = math.radians(TURN_RATE_DEG_S)

# Control and physics
CONTROL_PERIOD_S: Final = 0.1
PHYSICS_TIMESTEP_S: Final = 0.005  # the protocol's upper bound, which the model file uses
STEP_LIMIT: Final = 600  # 60 s

# Percepts (mm, degrees, base_link). Exp. 5 and 7 have no obstacles, so no obstacle percepts.
STRIKER_PERCEPTS: Final = ("ball.distance", "ball.bearing", "goal.distance", "goal.bearing")
OBSTACLE_PERCEPTS: Final = ("obstacle.distance", "obstacle.bearing")
STRIKER_OBSTACLE_PERCEPTS: Final = (*STRIKER_PERCEPTS, *OBSTACLE_PERCEPTS)
NO_OBSTACLE_DISTANCE_MM: Final = 5000.0
NO_OBSTACLE_BEARING_DEG: Final = 0.0
NOISE_BEARING_SCALE_DEG: Final = 90.0  # as PROTOCOL.md: distance (1 + r N), bearing + r 90 deg N
NOISE_RATIOS: Final = (0.0, 0.05, 0.10, 0.15, 0.20)

# Skills (the Situation's and the Demonstration's ``skill``)
STRIKER: Final = "striker"
STRIKER_AVOID: Final = "striker_avoid"  # the avoidance skill of this world (exp. 6)
STRIKER_BOTH: Final = "striker_both"  # exp. 6: avoidance first, then the striker
STRIKER_SKILLS: Final = (STRIKER, STRIKER_AVOID, STRIKER_BOTH)

# Situations (metres, degrees)
ROBOT_X_M: Final = (-4.0, 0.0)
ROBOT_Y_M: Final = (-2.5, 2.5)
ROBOT_HEADING_DEG: Final = (-180.0, 180.0)
BALL_X_M: Final = (-1.0, 3.0)
BALL_Y_M: Final = (-2.0, 2.0)
BALL_MIN_ROBOT_DISTANCE_M: Final = 0.6
OBSTACLE_X_M: Final = (-1.5, 4.0)
OBSTACLE_Y_M: Final = (-2.5, 2.5)
OBSTACLE_SPACING_M: Final = 0.5  # (ours: centre to centre) from the robot, the ball, the mouth, each other
OBSTACLE_COUNTS: Final = (3, 5)
TRAIN_SITUATIONS: Final = 1000
TEST_SITUATIONS: Final = 300
CURVE_TEST_SITUATIONS: Final = 100  # learning-curve points use the first 100 test situations
TRAIN_SEED: Final = 5000
TEST_SEED: Final = 5001
AVOID_TRAIN_SEED: Final = 6000
AVOID_TEST_SEED: Final = 6001

# Avoidance skill situations: one obstacle 0.4-1.0 m ahead (gap), within +-30 deg of the heading.
AVOID_GAP_M: Final = (0.4, 1.0)
AVOID_OFFSET_DEG: Final = (-30.0, 30.0)
AVOID_STEP_LIMIT: Final = 40
AVOID_DONE_BEARING_DEG: Final = 60.0  # a demonstration ends once the obstacle is this far off ...
AVOID_DONE_GAP_M: Final = 1.0  # ... or its gap exceeds this
AVOID_BALL_BEHIND_M: Final = 1.0  # (ours) the ball lies this far beyond the obstacle's far side
AVOID_TRAIN_DEMONSTRATIONS: Final = 400  # (ours) as experiment 2

# The scripted teacher
APPROACH_OFFSET_M: Final = 0.35  # P = ball - 0.35 (goal - ball)/|goal - ball|
DRIFT_LIMIT_M: Final = 0.25  # back to P when the ball leaves the push line by more than this
TEACHER_TOLERANCE_DEG: Final = (9.0, 20.0)
# Late reactions and slips: PROTOCOL.md's, one rule for both worlds (ebn_core.worlds.teacher.human_errors).
TEACHER_COMBINE_MAX_BEARING_DEG: Final = 60.0  # two resources: walk + turn while t < |bearing| < 60
TEACHER_AVOID_GAP_M: Final = 0.2  # turn away while the nearest obstacle's gap is below this ...
TEACHER_AVOID_BEARING_DEG: Final = 60.0  # ... and it lies within +-60 deg ahead
TEACHER_AVOID_WALK_BEARING_DEG: Final = 30.0  # two resources: walk while turning once it is 30 deg off

# The person teacher (PROTOCOL.md, "The person teacher"): at this world's 10 Hz d is drawn once per
# demonstration from these (0.2-0.3 s). PROTOCOL.md's calibration, an independent implementation
# of the striker's teacher on 100 situations: success at d steps late.
PERSON_REACTION_STEPS: Final = (2, 3)
PROTOCOL_PERSON_TEACHER_SUCCESS: Final = {0: 1.0, 1: 1.0, 2: 1.0, 3: 0.91, 4: 0.61}
ARRIVAL_RADIUS_M: Final = 0.15  # (ours) the robot is "at P" within its own radius of it
PASS_CLEARANCE_M: Final = 0.30  # (ours) the ball "lies between": within this of the path to P
PASS_OFFSET_M: Final = 0.45  # (ours) the waypoint beside the ball, this far from its centre

# Experiments
EXP5_DEMONSTRATION_COUNTS: Final = (30, 60, 120, 240, 480)
EXP5_HEADLINE_COUNT: Final = 240
GOALS: Final = {"exp5": 0.90, "exp6": 0.80, "exp7": 0.80}

# What the protocol's calibration measured (references for the reports, not targets).
CALIBRATION_TEACHER_SUCCESS: Final = {1: 1.0, 2: 1.0}
CALIBRATION_TEACHER_MEAN_STEPS: Final = {1: 351.0, 2: 316.0}
CALIBRATION_TEACHER_NOISE_SUCCESS: Final = {0.10: 0.91, 0.15: 0.67}
CALIBRATION_SPEED_X_REAL_TIME: Final = {0: (630.0, 840.0), 5: (340.0, 430.0)}
