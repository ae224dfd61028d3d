"""``simulate`` and ``launch`` refuse a bad scenario or ``--duration`` before anything runs or is
written (issue 23, items 4 to 6): exit 2, one line naming the key or the option, no bag."""
from pathlib import Path

import pytest
import yaml

from fatigue_dhm_ros import cli
from fatigue_dhm_ros.core.config.params import ParameterError, load_params
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.tools import launcher

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"


def scenario_file(tmp_path, **changes) -> Path:
    """config/reference.yaml with flat ``changes`` (dots in the keys as ``__``)."""
    flat = {**load_params(CONFIG), **{k.replace("__", "."): v for k, v in changes.items()}}
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": flat}}))
    return path


@pytest.fixture
def no_processes(monkeypatch):
    """``launch`` must fail before it starts a node: starting one fails the test at once."""
    def refuse(args):
        raise AssertionError("launch started the graph")
    monkeypatch.setattr(launcher, "run_processes", refuse)


def refused(capsys, argv, *needles):
    assert cli.main([str(a) for a in argv]) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.mark.parametrize("command", ["simulate", "launch"])
def test_an_unknown_perturbation_frame_fails_at_validation(capsys, tmp_path, no_processes, command):
    """It used to crash physics (a traceback and exit 1; launch left an empty bag behind)."""
    config = scenario_file(tmp_path, perturbations__push__frame="grip_x")
    bag = tmp_path / "bag"
    refused(capsys, [command, config, "--duration", 0.1, "--bag", bag],
            "parameter 'perturbations.push.frame': 'grip_x' is not a body frame", "grip_r", "fingertip_l")
    assert not bag.exists()


def test_input_frames_are_checked_with_the_scenario():
    flat = {**load_params(CONFIG), "perturbations.input_frames": ["grip_r", "palm"]}
    with pytest.raises(ParameterError, match="'perturbations.input_frames': 'palm' is not a body frame"):
        Scenario.from_params(flat)


@pytest.mark.parametrize("change, needle", [
    ({"fatigue__imposed__lod": 0.5}, "unknown parameter 'fatigue.imposed.lod'"),   # a nested typo
    ({"fatigue__imposed__load": 1.5}, "'fatigue.imposed.load' must be <= 1.0"),     # a range
    ({"recorder__storag": "mcap"}, "unknown parameter 'recorder.storag'"),          # the recorder's
])
def test_launch_runs_the_checks_of_the_nodes_before_it_starts_them(capsys, tmp_path, no_processes, change, needle):
    """Each was found only inside the nodes: seven processes printing it, exit 1."""
    bag = tmp_path / "bag"
    refused(capsys, ["launch", scenario_file(tmp_path, **change), "--bag", bag], needle)
    assert not bag.exists()


@pytest.mark.parametrize("command", ["simulate", "launch"])
@pytest.mark.parametrize("value", ["-5", "nan", "inf", "0"])
def test_duration_errors_name_the_option(capsys, tmp_path, no_processes, command, value):
    """-5 and nan used to blame the file's sim.duration; 0 wrote a bag of 0 steps (exit 0)."""
    bag = tmp_path / "bag"
    err = refused(capsys, [command, CONFIG, f"--duration={value}", "--bag", bag],
                  f"--duration {float(value):g}: must be a finite number of sim seconds > 0")
    assert "sim.duration" not in err and str(CONFIG) not in err
    assert not bag.exists()


def test_a_file_duration_of_zero_names_the_key(capsys, tmp_path):
    refused(capsys, ["simulate", scenario_file(tmp_path, sim__duration=0.0), "--bag", tmp_path / "bag"],
            "parameter 'sim.duration' must be > 0.0")
