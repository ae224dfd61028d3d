# Movement plus force exertion: reach to a part on a bench at elbow height 40 cm in front of
# the elbow, push it 5 cm forward with 40 N for 3 s, return to the rest posture (arm hanging)
# and rest; every 10 s for 20 min. Right hand (grip point), closed-loop 3CC on every
# coordinate. Targets relative to the operator's landmarks (core/model/landmarks.py).
/**:
  ros__parameters:
    human:
      stature: 1.75            # m
      mass: 75.0               # kg
      sex: male
    sim:
      dt: 0.01                 # s
      duration: 1200.0         # s: 20 min
    scenario:
      name: reach_push_return
      description: "reach to a bench part at elbow height 40 cm forward, push it 5 cm forward with 40 N for 3 s, return to rest, every 10 s, 20 min"
    controller:
      tasks:
        com:                   # centre of mass 5 cm ahead of this operator's standing CoM (which
          offset: [0.05, 0.0, 0.0]   # is above the ankles), so the push can be resisted: statics put
                               # the CoP F·h/(m g) = 40 N · 1.15 m / 736 N = 6.2 cm behind the CoM
                               # while the hand pushes at elbow height, and the heel edge is 4.4 cm
                               # behind the ankle (the CoM 0.2 cm ahead of it): 5 + 0.2 - 6.2 + 4.4
                               # = 3.4 cm of margin in statics (31.6 mm measured without fatigue).
          weight: 100.0        # tracked: at weight 10 the CoM sat 1.5 cm behind its target in the
                               # push, the CoP 1.8 mm from the heel edge, and the operator fell
                               # backwards in cycle 32 (CHANGELOG.md, 2026-12-16, "Work tasks")
    task:
      phases: [reach, push, return, rest]
      cycles: 120              # 120 x 10 s = 20 min
      reach:
        duration: 1.5
        hand_r:
          origin: elbow_r      # standing elbow height, in front of the elbow
          offset: [0.40, 0.0, 0.0]
      push:
        duration: 3.0
        hand_r:
          origin: elbow_r
          offset: [0.45, 0.0, 0.0]
        force:                 # the part pushes back on the hand: 40 N towards -x
          frame: grip_r
          magnitude: 40.0
          direction: [-1.0, 0.0, 0.0]
          ramp: 0.3
          release: 0.3
      return:
        duration: 1.5
        hand_r:
          origin: grip_r       # back to the rest posture, arm hanging
      rest:
        duration: 4.0
      stop:
        criterion: target_miss
        tolerance: 0.03
        cycles: 3
