# The reference scenario (config/reference.yaml: a standing operator holds the right hand
# in place against a 15 N push to the right while the right shoulder's abduction/adduction
# and rotation capacity follows the imposed 3CC response to a sustained 70 % MVC exertion)
# with fatigue-aware posture adaptation (controller.adaptation.model: static_effort,
# core/control/posture_adaptation.py, docs/guide/posture-adaptation.md): the posture reference
# drifts, in the null space of the hand and CoM tasks, down the fatigue-weighted static
# effort, so another joint takes over from the fatigued shoulder before its bound binds
# and the constrained controller no longer pulls back to the unfatigued posture (the
# limit cycle of reference.yaml). Compared with reference.yaml in docs/validation.md.
/**:
  ros__parameters:
    human:
      stature: 1.75            # m
      mass: 75.0               # kg
      sex: male
    sim:
      dt: 0.01                 # s, control period
      duration: 300.0          # s
    scenario:
      name: reference_adaptive
      description: "reference.yaml with posture adaptation (static_effort): standing, right elbow flexed 90 deg, hand and CoM held, 15 N push to the right (-y) on the right hand, imposed fatigue of arm_add_r and arm_rot_r"
      initial_posture:
        elbow_flex_r: 1.5707963267948966
    perturbations:
      names: [push]
      push:
        frame: grip_r          # grip point in the right palm
        force: [0.0, -15.0, 0.0]   # N, world frame: 15 N to the right
        start: 1.0             # s
        ramp: 0.5              # s
        hold: 1.0e9            # s: until the end of the run
    fatigue:
      coordinates: [arm_add_r, arm_rot_r]
      imposed:
        coordinates: [arm_add_r, arm_rot_r]
        load: 0.7              # fraction of MVC (reference paper, Fig. 2): capacity -> R/(F+R) = 0.0845
        start: 0.0
    controller:
      adaptation:
        model: static_effort   # the posture reference drifts down the fatigue-weighted static effort
