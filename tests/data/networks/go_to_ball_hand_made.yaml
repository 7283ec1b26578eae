# tests/data/networks/go_to_ball_hand_made.yaml: A go-to-ball network written by hand: turn toward the ball, walk (one resource).
# Extended Behavior Network (ebn-network v1); see ebn_core/ebn/network_file.py
format: ebn-network
version: 1
source: {}
parameters:
  beta: 0.5
  gamma: 0.9
  delta: 0.8
  theta: 0.6
  theta_decay: 0.9
  p: 0.5
  t_norm: min
  sigmoid: false
  sigmoid_lambda: 5.0
  sigmoid_mu: 0.55
  decay: multiplicative
  selection: concurrent
  max_steps: 10
  epsilon: 0.01
  threshold_floor: 1.0e-05
  synchronous: true
propositions:
- name: ball_left
  membership: {percept: ball.bearing, trapezoid: [8.0, 16.0, .inf, .inf]}
- name: ball_ahead
  membership: {percept: ball.bearing, trapezoid: [-16.0, -8.0, 8.0, 16.0]}
- name: ball_right
  membership: {percept: ball.bearing, trapezoid: [-.inf, -.inf, -16.0, -8.0]}
- name: ball_near
  membership: {percept: ball.distance, trapezoid: [-.inf, -.inf, 250.0, 350.0]}
goals:
- name: go_to_ball
  condition: [ball_near, ball_ahead]
  importance: 1.0
  relevance: []
resources:
- {name: legs, capacity: 1}
modules:
- name: turn_left_to_ball
  precondition: [ball_left]
  action: turn_left
  effects:
  - {literal: ball_ahead, probability: 0.8}
  resources: {legs: 1}
- name: turn_right_to_ball
  precondition: [ball_right]
  action: turn_right
  effects:
  - {literal: ball_ahead, probability: 0.8}
  resources: {legs: 1}
- name: walk_to_ball
  precondition: [ball_ahead]
  action: walk
  effects:
  - {literal: ball_near, probability: 0.7}
  resources: {legs: 1}
