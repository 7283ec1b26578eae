# Goals of the skill "go to ball" (PROTOCOL.md: reached when ball.distance <= 300 and
# |ball.bearing| <= 20). Each proposition is 1 wherever the protocol's condition holds and falls to
# 0 across `soft` outside it, so "reached" in the protocol is fully true here. The soft widths are
# about one action's worth: one walk (100 mm), and a few degrees of bearing (a 17 deg turn crosses
# it in one step), so the learner sees the goal come true at the step it does.
propositions:
  ball_close:
    percept: ball.distance
    at_most: 300
    soft: 100
    description: the ball is within reach (protocol's 300 mm)
  ball_in_front:
    percept: ball.bearing
    between: [-20, 20]
    soft: 5
    description: the ball is in front (|bearing| <= 20 deg)
goals:
  - name: go_to_ball
    condition: [ball_close, ball_in_front]
    importance: 1.0
    relevance: []
