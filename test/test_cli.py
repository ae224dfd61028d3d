"""cli.main: every project error becomes one line on stderr and its exit code; a tool
module that cannot be imported is named, never skipped."""
import pytest

from fatigue_dhm_ros import cli
from fatigue_dhm_ros.core.bagio.bag import BagError
from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.errors import FatigueDHMError, RunError
from fatigue_dhm_ros.messages import MessageError
from fatigue_dhm_ros.tools import model


def raising(exc):
    def run(args):
        raise exc
    return run


def test_parameter_error_is_one_line_and_exit_2(monkeypatch, capsys):
    monkeypatch.setattr(model, "run", raising(ParameterError("sim.dt: must be > 0,\n  got -1")))
    assert cli.main(["model", "-o", "-"]) == 2
    captured = capsys.readouterr()
    assert captured.err == "fatigue-dhm model: error: sim.dt: must be > 0, got -1\n"
    assert captured.out == ""


@pytest.mark.parametrize("exc, code", [(BagError("bag x: cannot open"), 2), (MessageError("/clock: bad"), 2),
                                       (RunError("physics diverged"), 1)])
def test_each_project_error_maps_to_its_exit_code(monkeypatch, capsys, exc, code):
    assert isinstance(exc, FatigueDHMError)
    monkeypatch.setattr(model, "run", raising(exc))
    assert cli.main(["model", "-o", "-"]) == code
    assert capsys.readouterr().err == f"fatigue-dhm model: error: {exc}\n"


def test_other_exceptions_are_not_swallowed(monkeypatch):
    monkeypatch.setattr(model, "run", raising(ZeroDivisionError("a bug")))
    with pytest.raises(ZeroDivisionError):
        cli.main(["model", "-o", "-"])


def test_a_tool_module_that_fails_to_import_is_named(monkeypatch, capsys):
    monkeypatch.setattr(cli, "TOOL_MODULES", cli.TOOL_MODULES + ("no_such_tool",))
    assert cli.main(["model", "-o", "-"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("fatigue-dhm: error: tool module fatigue_dhm_ros.tools.no_such_tool cannot be imported")
    assert err.count("\n") == 1


def test_output_into_a_closed_pipe_ends_quietly():
    """Issue 23.10: `fatigue-dhm population --json | head` printed a BrokenPipeError traceback.
    The reader closes after 10 bytes of a much longer output (876 kB, far more than a pipe's
    64 KiB buffer): exit 141 (128 + SIGPIPE), nothing on stderr."""
    import subprocess

    from conftest import fatigue_dhm_command

    proc = subprocess.Popen([*fatigue_dhm_command(), "population", "--n", "2000", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert len(proc.stdout.read(10)) == 10
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert proc.returncode == cli.BROKEN_PIPE_EXIT == 141, err
    assert "Traceback" not in err and "BrokenPipe" not in err
