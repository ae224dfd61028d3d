"""A bag alone re-runs its result: `fatigue-dhm params BAG` + `simulate` reproduce the bag."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.bagio.rundata import load_run
from fatigue_dhm_ros.core.config.params import load_params

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "fatigue_dhm_ros.cli"]


def run(*argv):
    res = subprocess.run([*CLI, *map(str, argv)], capture_output=True, text=True, timeout=300)
    return res


@pytest.mark.slow   # two simulate processes
def test_params_from_bag_rerun_gives_the_same_run(tmp_path):
    first, second, params = tmp_path / "first", tmp_path / "second", tmp_path / "rerun.yaml"
    # an edited scenario, so the re-run cannot succeed by reading config/reference.yaml
    cfg = tmp_path / "edited.yaml"
    cfg.write_text((ROOT / "config" / "reference.yaml").read_text()
                   .replace("force: [0.0, -15.0, 0.0]", "force: [0.0, -25.0, 0.0]")
                   .replace("start: 1.0 ", "start: 0.2 "))
    assert run("simulate", cfg, "--duration", 1.0, "--bag", first, "--quiet").returncode == 0
    res = run("params", first, "-o", params)
    assert res.returncode == 0, res.stderr
    flat = load_params(params)
    assert flat["perturbations.push.force"] == [0.0, -25.0, 0.0] and flat["sim.duration"] == 1.0
    assert run("simulate", params, "--bag", second, "--quiet").returncode == 0
    a, b = load_run(first), load_run(second)
    assert len(a.times) == len(b.times) == 100
    for field in ("q", "qd", "tau_cmd", "tau_des", "contact_wrenches", "external_wrench", "fatigue_state"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.abs(a.external_wrench[-1]).max() == 25.0


def test_params_of_a_missing_bag_is_a_clear_error(tmp_path):
    res = run("params", tmp_path / "nope", "-o", tmp_path / "x.yaml")
    assert res.returncode == 2 and "nope" in res.stderr and not (tmp_path / "x.yaml").exists()


def test_bag_records_the_software_and_every_resolved_default(tmp_path):
    """The stored parameters are the resolved set (a default the file does not give is
    there with its value), the given keys are listed, and the code is named: version and,
    in this git checkout, the commit that `git rev-parse HEAD` gives."""
    from fatigue_dhm_ros.core.bagio.bag import open_bag, params_from_metadata
    from fatigue_dhm_ros.core.simulation.physics import PhysicsConfig

    bag_dir = tmp_path / "b"
    assert run("simulate", ROOT / "config" / "reference.yaml", "--duration", 0.05, "--bag", bag_dir,
               "--quiet").returncode == 0
    given = load_params(ROOT / "config" / "reference.yaml")
    with open_bag(bag_dir) as r:
        flat, meta = params_from_metadata(r.metadata), r.metadata
    assert "physics.friction" not in given and flat["physics.friction"] == PhysicsConfig.from_params({}).friction
    assert "strength.scale_of.knee_angle_r" in flat and len(flat) > 200 and set(given) <= set(flat)
    assert "sim.duration" in meta["params_given"] and "physics.friction" not in meta["params_given"]
    sw = meta["software"]
    assert sw["package"] == "fatigue_dhm_ros" and sw["version"] == "0.1.0"
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0 and (ROOT / ".git").exists():
        assert sw["commit"] == head.stdout.strip() and isinstance(sw["dirty"], bool)


def test_resolved_parameters_resolve_to_themselves_for_every_shipped_scenario():
    """Writing the defaults changes nothing a reader sees: resolving the resolved set gives it
    back (a preset and stature/mass, both 'given', would fail here)."""
    from fatigue_dhm_ros.core.runtime.provenance import resolved_params

    for path in sorted((ROOT / "config").glob("*.yaml")):
        if path.name.startswith("study"):
            continue
        once = resolved_params(load_params(path))
        assert resolved_params(once) == once, path.name


def test_a_parameter_this_version_no_longer_has_is_named(tmp_path):
    """A bag from an (imagined) older version whose parameter was since removed: `params`
    writes the file (nothing lost) and fails with exit 2 naming the key and the version."""
    from fatigue_dhm_ros import messages
    from fatigue_dhm_ros.core.bagio.bag import BagWriter
    from fatigue_dhm_ros.core.config.params import dump_params
    from fatigue_dhm_ros.core.runtime.provenance import resolved_params, run_metadata

    flat = {"sim.dt": 0.01, "sim.duration": 0.02}
    meta = run_metadata(flat)
    meta["params"] = dump_params({**resolved_params(flat), "physics.old_gain": 2.0})
    meta["software"] = {"package": "fatigue_dhm_ros", "version": "0.0.9", "commit": "0123456789abcdef"}
    with BagWriter(str(tmp_path / "old"), "mcap", meta) as w:
        w.add_topic(messages.JOINT_STATES, messages.TOPICS[messages.JOINT_STATES].msgtype)
    out = tmp_path / "rerun.yaml"
    res = run("params", tmp_path / "old", "-o", out)
    assert res.returncode == 2, res.stderr
    assert "'physics.old_gain'" in res.stderr and "0.0.9" in res.stderr and "0123456789" in res.stderr
    assert load_params(out)["physics.old_gain"] == 2.0        # written: the user can remove it by hand
