# The Fuller pointing task across a population, each operator until the exertion stop.
#
# What it reproduces: the repetitive pointing task to exhaustion of Fuller, Lomond, Fung &
# Côté (2009, J Electromyogr Kinesiol 19:1043; base scenario config/fuller_reaching.yaml:
# standing, the right index fingertip alternately at 100 % and 30 % of arm length at
# shoulder height, elbow at shoulder height, one movement per second), done by 40 operators
# sampled from ANSUR II, 20 men and 20 women (sex: both alternates the sexes: men at even
# operator indices). Each run ends at the protocol's stop rule: Borg CR-10 exertion = 8, as
# in the Fuller et al. 2009 and Côté-lab protocols (the base's task.stop.criterion: exertion,
# the model's Borg proxy of the right upper limb's muscle-group units, core/model/exertion.py), or
# at the protocol's 20 min cap (duration below): such a run is right-censored. The summary
# gives each operator's time to stop and its distribution by sex, the percent capable over
# time (fatigue-dhm capable DIR), the share showing each Fuller compensation, and the cycle
# envelopes of early against late cycles; operators.csv has one row per operator.
#
# Between-subject spread (core/model/population.py, core/model/between_subject.py), on for every sampled
# operator: one log-normal Γ_max factor per coordinate (Harbo et al. 2012 residual CVs per
# sex where a regression exists, strength_cv 18.9 % elsewhere, Stebbings et al. 2014) and one
# endurance factor per 3CC group (F and R divided by it; knee and elbow per sex from Maughan
# et al. 1986 and Hunter et al. 2004, endurance_cv 33.3 % elsewhere). The muscle-group units'
# assumptions are included: the units of fatigue.unit_map: upper_limb take their F and R
# from the fatigue.groups rows the population scales, so the upper trapezius units
# (upper_trapezius_r/_l) run on fatigue.groups.trapezius, the assumed row (Hummel et al. 2005
# endurance at 30 % MVC; core/model/fatigue.py), whose F and R are divided by the operator's pooled
# endurance factor (33.3 % CV: no published between-subject spread of trapezius endurance)
# like every other row (checked: test/test_study_fuller_population.py).
#
# Run (local workers, or a Ray cluster started with `ray start --head`: add --address auto
# or --address HOST:PORT):
#   fatigue-dhm study config/study_fuller_population.yaml --out out/fuller_population --workers 2
# Quick look without editing this file (4 operators, 60 s each: 24 000 steps, about half a
# minute on an idle machine, an estimate; 2 operators of 30 s, --workers 1, took 25 s wall
# here, 6 s of it starting Ray, under load at ~700 steps/s):
#   fatigue-dhm study config/study_fuller_population.yaml --out /tmp/fuller_quick --n 4 --max-duration 60
# then: fatigue-dhm capable DIR [--json]
#
# Expected wall time, an ESTIMATE, not a measurement: a 600 s Fuller run is ~61 000 control
# steps at ~1300 steps/s on an idle core ≈ 47 s CPU; if the runs stop near 600 s (their time
# to Borg 8 is what the study measures), 40 runs on 2 workers ≈ 16 min idle; up to twice that
# if runs reach the 1200 s cap, and longer on a busy machine. Format: docs/reference/study-format.md; guide: docs/guide/studies.md.
/**:
  ros__parameters:
    study:
      name: study_fuller_population
      description: "40 sampled operators (20 men, 20 women) x the Fuller 2009 pointing task until Borg CR-10 = 8 or 20 min"
      base: fuller_reaching.yaml   # next to this file, or in the package's config/
      duration: 1200.0             # s: the protocol's 20 min cap (a run stops earlier at Borg 8)
      population:
        source: sample
        n: 40                      # 20 of each sex (sex: both is balanced)
        sex: both
        seed: 0
        group_cvs: true            # per-group CVs where a source gives them (the default, explicit)
        # strength_cv / endurance_cv: the defaults of core/model/population.py (0.189, 0.333)
      output:
        bags: false
        decimation: 10             # signals every 10 steps (0.1 s: 20 samples per 2 s cycle)
        envelope_period: 1.0       # s, time grid of the time envelopes in summary.json
        cycles: 10                 # early = cycles 1-10, late = each run's last 10 before its stop
