# tests/data/networks/go_to_ball_one_resource.yaml: A hand-made go-to-ball network over the protocol's percepts, one resource (legs).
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
- name: near
  membership: {percept: ball.distance, trapezoid: [-.inf, -.inf, 250.0, 350.0]}
- name: ahead
  membership: {percept: ball.bearing, trapezoid: [-25.0, -15.0, 15.0, 25.0]}
- name: left
  membership: {percept: ball.bearing, trapezoid: [15.0, 25.0, .inf, .inf]}
- name: right
  membership: {percept: ball.bearing, trapezoid: [-.inf, -.inf, -25.0, -15.0]}
- name: reached
  membership: {percept: ball.distance, trapezoid: [-.inf, -.inf, 300.0, 300.0]}
goals:
- name: go_to_ball
  condition: [reached]
  importance: 1.0
  relevance: []
resources:
- {name: legs, capacity: 1}
modules:
- name: walk_to_ball
  precondition: [ahead, not near]
  action: walk
  effects:
  - {literal: near, probability: 0.8}
  - {literal: reached, probability: 0.5}
  resources: {legs: 1}
- name: turn_to_left
  precondition: [left]
  action: turn_left
  effects:
  - {literal: ahead, probability: 0.9}
  resources: {legs: 1}
- name: turn_to_right
  precondition: [right]
  action: turn_right
  effects:
  - {literal: ahead, probability: 0.9}
  resources: {legs: 1}
