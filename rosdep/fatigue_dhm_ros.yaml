# rosdep keys for the pip packages fatigue_dhm_ros needs that ros/rosdistro does not define
# (checked against rosdistro's rosdep/python.yaml and base.yaml at 8468e88, 2026-08-22;
# python3-ruff-pip is rosdistro's since 2024-01, ros/rosdistro#39543). Use:
#   echo "yaml file://$PWD/rosdep/fatigue_dhm_ros.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-fatigue-dhm.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# The pip package names and ranges are those of requirements.txt.
python3-daqp-pip:
  debian: {pip: {packages: [daqp]}}
  ubuntu: {pip: {packages: [daqp]}}
python3-osqp-pip:
  debian: {pip: {packages: [osqp]}}
  ubuntu: {pip: {packages: [osqp]}}
python3-mcap-pip:
  debian: {pip: {packages: [mcap]}}
  ubuntu: {pip: {packages: [mcap]}}
python3-zstandard-pip:
  debian: {pip: {packages: [zstandard]}}
  ubuntu: {pip: {packages: [zstandard]}}
python3-ray-pip:
  debian: {pip: {packages: [ray]}}
  ubuntu: {pip: {packages: [ray]}}
python3-opensim-pip:
  debian: {pip: {packages: [opensim]}}
  ubuntu: {pip: {packages: [opensim]}}
python3-nanobind-pip:        # the compiled step core (native/, docs/reference/compiled-core.md)
  debian: {pip: {packages: [nanobind]}}
  ubuntu: {pip: {packages: [nanobind]}}
python3-scikit-build-core-pip:
  debian: {pip: {packages: [scikit-build-core]}}
  ubuntu: {pip: {packages: [scikit-build-core]}}
cmeel-eigen-pip:
  debian: {pip: {packages: [cmeel-eigen]}}
  ubuntu: {pip: {packages: [cmeel-eigen]}}
