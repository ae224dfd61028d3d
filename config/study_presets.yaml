# The six ANSUR II presets (male/female P5, P50, P95; core/model/anthropometry.py) on the reference
# experiment (config/reference.yaml, 300 s: 15 N push, imposed 70 % MVC shoulder fatigue),
# average strength and fatigability. Format: docs/reference/study-format.md.
#   fatigue-dhm study config/study_presets.yaml --out out/study_presets --workers 2
/**:
  ros__parameters:
    study:
      name: study_presets
      description: "six ANSUR II presets on the reference experiment"
      base: reference.yaml
      population:
        source: presets
        presets: [male-p5, male-p50, male-p95, female-p5, female-p50, female-p95]
      output:
        bags: false
        decimation: 10
        envelope_period: 1.0
