# tests/data/networks/kick_approach_search.yaml: EBN_SPEC.md's worked example: K kick, A approach, S search on one unit of legs.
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
- {name: ballNear}
- {name: ballVisible}
- {name: scored}
goals:
- name: score
  condition: [scored]
  importance: 0.8
  relevance: []
resources:
- {name: legs, capacity: 1}
modules:
- name: K
  precondition: [ballNear]
  action: walk
  effects:
  - {literal: scored, probability: 0.6}
  resources: {legs: 1}
- name: A
  precondition: [ballVisible]
  action: walk
  effects:
  - {literal: ballNear, probability: 0.9}
  resources: {legs: 1}
- name: S
  precondition: []
  action: turn_left
  effects:
  - {literal: ballVisible, probability: 0.7}
  - {literal: not ballNear, probability: 0.3}
  resources: {legs: 1}
