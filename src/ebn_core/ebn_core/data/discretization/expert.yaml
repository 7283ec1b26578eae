# The expert's discretization: the cut points and interval names a person who knows the task and
# the scripted teacher (PROTOCOL.md) would choose. Interval i holds cuts[i-1] < x <= cuts[i].
# `overlap` is the width (in the percept's unit) of the soft edge around each cut, where the
# memberships of the two neighbouring intervals cross; it is clipped so edges never cross.
percepts:
  ball.distance:
    # near: within the goal's reach (300); mid: a few walks (100 mm each) away, where a bearing
    # error grows fast as the robot closes in; far: everything beyond.
    cuts: [300, 1000]
    names: [ball_near, ball_mid, ball_far]
    overlap: 100
  ball.bearing:
    # The teacher turns when |bearing| exceeds its tolerance t ~ U(9, 20): 9 and 20 bound that
    # range, so "ahead" (|b| <= 9) always means walk, "slightly" (9..20) may go either way, and
    # beyond 20 the teacher always turns. 60 is where a two-resource teacher stops walking while
    # it turns (walk + turn only when t < |b| < 60). Left is positive.
    cuts: [-60, -20, -9, 9, 20, 60]
    names: [ball_far_right, ball_right, ball_slightly_right, ball_ahead, ball_slightly_left, ball_left, ball_far_left]
    overlap: 4
  obstacle.distance:
    # The avoid goal and the teacher's rule both use 500 (the gap): near means "turn away now",
    # 250 separates "about to touch" from "near".
    cuts: [250, 500]
    names: [obstacle_very_near, obstacle_near, obstacle_far]
    overlap: 100
  obstacle.bearing:
    # The teacher avoids while |obstacle.bearing| < 70 and treats |b| < 3 as dead ahead (it then
    # turns toward the ball's side); beyond 70 the obstacle is beside the robot and it walks.
    cuts: [-70, -3, 3, 70]
    names: [obstacle_beside_right, obstacle_front_right, obstacle_dead_ahead, obstacle_front_left, obstacle_beside_left]
    overlap: 2
