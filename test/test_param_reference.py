"""docs/reference/parameters-generated.md is what scripts/param_reference.py writes from the
configuration tree, and it lists every key a node declares."""
import subprocess
import sys
from pathlib import Path

from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.core.runtime.config_tree import ScenarioConfig
from fatigue_dhm_ros.core.runtime.param_reference import families, key_table

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "reference" / "parameters-generated.md"


def test_committed_page_is_current():
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "param_reference.py"), "--check"],
                         capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, res.stderr


def test_page_lists_every_key_of_the_tree_with_its_unit_and_range():
    text = PAGE.read_text()
    keys = ScenarioConfig.from_params(load_params(ROOT / "config" / "reach_push_return.yaml")).keys
    for row in families(keys):
        assert f"| `{row}` |" in text, row
    assert "| `sim.dt` | number | 0.01 | s | >= 0.0001; <= 0.1 | control period: one physics step of the loop |" in text
    assert "| `fatigue.groups.*.F` | number | " in text and "shoulder: 0.0182" in text
    assert "| `physics.contact_model` | string | 'point' |  | one of point, rigid6d |" in text


def test_key_table_with_values_and_one_row_per_key():
    flat = {"sim.dt": 0.005, "strength.scale_of.knee_angle_r": 0.9}
    keys = ScenarioConfig.from_params(flat).keys
    table = key_table(keys, values=flat, joined=False)
    assert "| `sim.dt` | number | 0.005 | 0.01 | s |" in table
    assert "| `strength.scale_of.knee_angle_r` | number | 0.9 | 1.0 | 1 |" in table
    assert "| `strength.scale_of.elbow_flex_r` | number | (default) | 1.0 |" in table
    assert "| `strength.scale_of.*` | number | 0.9 | 1.0 | 1 |" in key_table(keys, values=flat)
