# Repetitive pointing to exhaustion (Fuller, Lomond, Fung & Côté 2009, J Electromyogr
# Kinesiol 19:1043; the Côté-lab protocol as in Savin 2019 §5.1.1 and Bouffard et al. 2018):
# standing; two targets at shoulder height in front of the right shoulder, the distal one at
# 100 % of arm length and the proximal one at 30 %; the index fingertip points alternately at
# them while the elbow stays at shoulder height; the left arm hangs at rest; one movement per
# second (a 2 s out-and-back cycle); until the protocol's stop rule, Borg CR-10 = 8 (the
# model's Borg proxy, core/model/exertion.py; task.stop below), or 20 min. Closed-loop 3CC on every
# coordinate (fatigue.coordinates: all), with the upper limbs' directions joined into
# muscle-group units (fatigue.unit_map: upper_limb, core/model/fatigue_units.py: one deltoid unit
# for flexion and abduction, the upper trapezius on its own row, ...).
# Targets are relative to the operator's own landmarks (core/model/landmarks.py): one file fits
# every operator and preset.
/**:
  ros__parameters:
    human:
      stature: 1.75            # m
      mass: 75.0               # kg
      sex: male
    sim:
      dt: 0.01                 # s
      duration: 1200.0         # s: 20 min cap
    scenario:
      name: fuller_reaching
      description: "repetitive pointing at shoulder height, right index fingertip, distal 100 % / proximal 30 % of arm length, 1 movement per second, until target miss or 20 min (Fuller et al. 2009)"
      initial_posture:         # near the proximal target (see docs/guide/tasks.md)
        arm_flex_r: 1.0
        arm_add_r: -0.9
        elbow_flex_r: 1.6
    fatigue:
      unit_map: upper_limb     # muscle-group 3CC units of both arms (docs/guide/fatigue-units.md)
      exertion:
        enabled: true          # /dhm/exertion (Borg CR-10 proxy) and /dhm/fatigue_units
        # the rating is of the reaching limb ("fatigue ... introduced to the upper limb region as
        # indicated by ratings of perceived exertion", Fuller 2011, PhD thesis, McGill): the right
        # girdle, shoulder, elbow, forearm and wrist units, not the legs that hold the stance
        units: [upper_trapezius_r, sc_elevation_r-, sc_protraction_r+, sc_protraction_r-, deltoid_ant_mid_r,
                shoulder_ext_add_r, internal_rotators_r, external_rotators_r, elbow_flexors_r, elbow_extensors_r,
                pro_sup_r+, pro_sup_r-, wrist_flex_r+, wrist_flex_r-, wrist_dev_r+, wrist_dev_r-]
    controller:
      frame_tasks: [hand_r, elbow_r, trunk]
      tasks:
        hand_r:
          frame: fingertip_r   # pointing with the index fingertip
          weight: 30.0
          kp: 100.0
        elbow_r:               # "the elbow stays at shoulder height": its height only
          frame: forearm_r     # the elbow joint centre
          axes: [z]            # a partial task (core/control/axis_task.py): the horizontal
                               # position of the elbow is left to the pointing
          weight: 10.0         # without fatigue: elbow height within 5 mm, fingertip within 6 mm (test)
          kp: 100.0
        trunk:                 # thorax held upright where it starts (no task target: held)
          frame: thorax
          weight: 1.0
          orientation_weight: 10.0
          kp: 50.0
      adaptation:              # fatigue-aware posture adaptation (docs/guide/posture-adaptation.md): the
        model: static_effort   # posture reference drifts down the fatigue-weighted static effort,
        tasks: [hand_r, elbow_r, com]   # keeping the fingertip, the elbow height and the CoM (the
                               # trunk may move); `model: none` is the paper's bound-only behaviour
        capacity_angle: true   # the strength curves' slope enters the effort's gradient (without it the
                               # girdle drifts down and the arm up, against Fuller et al. 2009)
    task:
      phases: [distal, proximal]
      cycles: 0                # until the stop criterion or sim.duration
      distal:
        duration: 1.0          # s: one movement per second
        hand_r:
          origin: shoulder_r
          scaled_offset: [1.0, 0.0, 0.0]
        elbow_r:               # elbow at this operator's standing shoulder height (axes [z])
          origin: shoulder_r
      proximal:
        duration: 1.0
        hand_r:
          origin: shoulder_r
          scaled_offset: [0.3, 0.0, 0.0]
        elbow_r:
          origin: shoulder_r
      stop:
        criterion: exertion    # Fuller et al. 2009 / Côté lab: the subject rates Borg CR-10 = 8
        threshold: 8.0         # Borg CR-10 of the model's proxy (core/model/exertion.py)
        # criterion target_miss instead: the fingertip off its target or the elbow below
        # shoulder height by more than `tolerance` in `cycles` consecutive cycles
        tolerance: 0.03        # m
        cycles: 3
        tasks: [hand_r, elbow_r]   # the protocol prescribes both: the fingertip on the target and the
                               # elbow at shoulder height; a subject who can no longer keep the elbow
                               # up can no longer do the task as prescribed (docs/guide/tasks.md)
