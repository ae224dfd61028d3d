# Reference scenario (imposed fatigue): a standing operator holds the right hand in place
# against a 15 N push to the right while the right shoulder's abduction/adduction and
# rotation capacity follows the 3CC response to a sustained 70 % MVC exertion (the
# reference paper's first experiment, "the shoulder obeys the evolution of Fig. 2").
# Whether a shoulder bound binds is decided by two things set here: the operator (his
# Gamma_max, core/model/strength_sources.py) and the imposed curve, whose capacity falls towards
# R/(F+R) = 8.45 % of Gamma_max (shoulder row, Frey-Law 2012). A bound binds once that
# floor times Gamma_max is below the push's demand: for this man the internal-rotation
# bound can, the adduction bound cannot (docs/guide/scenarios.md, CHANGELOG.md 2026-12-18;
# config/reference_binding.yaml is the operator both of whose floors lie below the demand).
# Loadable by `--ros-args --params-file`, by `fatigue-dhm launch|simulate`, and by the library.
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
      name: reference
      description: "standing, right elbow flexed 90 deg, hand and CoM held, 15 N push to the right (-y) on the right hand, imposed fatigue of arm_add_r and arm_rot_r"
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
