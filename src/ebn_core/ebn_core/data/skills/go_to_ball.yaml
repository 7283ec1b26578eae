# The paper's skill "go to ball" (PROTOCOL.md) on the simulator's topics. The four percepts are the
# protocol's, read from what the robot perceives in base_link: /ball (the ball's centre) and
# /obstacles (every perceived obstacle's centre, possibly none). They come out bit-identical to
# ebn_core.worlds.percepts.percepts_from_positions: hypot * 1000, degrees(atan2), and the obstacle
# gap = nearest centre distance * 1000 - 300 (robot radius + obstacle radius).
format: ebn-skill
version: 1
name: go_to_ball
description: walk to the ball until it is within 300 mm and in front (|bearing| <= 20 deg)
percepts:
  ball.distance:
    topic: /ball
    type: geometry_msgs/msg/PointStamped
    extractor: distance
    units: mm
    frame: base_link
  ball.bearing:
    topic: /ball
    type: geometry_msgs/msg/PointStamped
    extractor: bearing
    units: deg
    frame: base_link
  obstacle.distance:
    topic: /obstacles
    type: geometry_msgs/msg/PoseArray
    extractor: nearest_gap
    units: mm
    frame: base_link
    parameters: {clearance: 300}
    absent: 5000      # no obstacle perceived (PROTOCOL.md)
  obstacle.bearing:
    topic: /obstacles
    type: geometry_msgs/msg/PoseArray
    extractor: nearest_bearing
    units: deg
    frame: base_link
    absent: 0
# The simulator publishes every step's percepts with the step's stamp (lockstep). No rate_hz: the
# protocol fixes a step's motion (0.1 s at the actions' Twists), not the rate steps are shown at
# (lockstep has none; in real time the sim's rate parameter, 10 Hz by default, 5 Hz for a person
# in the quickstart). A reaction in seconds counts in the recording's rate_hz metadata or --rate.
step: {match: exact}
# One step moves 100 mm or turns 17 deg within the 0.1 s step period. The two resources are the
# robot's translation and rotation; with the learner's single resource (the paper's default) all
# three actions share one.
resources: {translation: 1, rotation: 1}
actions:
  walk: {twist: {linear.x: 1.0}, resources: [translation]}
  turn_left: {twist: {angular.z: 2.9670597283903604}, resources: [rotation]}
  turn_right: {twist: {angular.z: -2.9670597283903604}, resources: [rotation]}
# A common USB gamepad (teleop_twist_joy's defaults): left stick, deadman on button 0.
gamepad:
  joy: {axes: 6, buttons: 11}
  enable_button: 0
  require_enable_button: true
  axis_threshold: 0.5
  axis_linear.x: 1
  scale_linear.x: 1.0
  axis_angular.yaw: 0
  scale_angular.yaw: 2.9670597283903604
goals: go_to_ball
