# tests/data/networks/avoid_obstacle_hand_made.yaml: An avoid-obstacle network written by hand: turn right away from a close obstacle on the left.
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
- name: obstacle_close
  membership: {percept: obstacle.distance, trapezoid: [-.inf, -.inf, 400.0, 600.0]}
- name: obstacle_left
  membership: {percept: obstacle.bearing, trapezoid: [0.0, 5.0, .inf, .inf]}
goals:
- name: avoid_obstacle
  condition: [not obstacle_close]
  importance: 1.0
  relevance: []
resources:
- {name: legs, capacity: 1}
modules:
- name: turn_away_right
  precondition: [obstacle_close, obstacle_left]
  action: turn_right
  effects:
  - {literal: not obstacle_close, probability: 0.5}
  resources: {legs: 1}
