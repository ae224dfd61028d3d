"""The in-process loop reproduces a recorded run at every step, to a tolerance that holds on any machine.

The stored run was made on one machine; numpy's OpenBLAS picks its kernels per CPU, so the
same code gives results that differ by some 1e-11 between an Intel and an AMD processor
(1.2e-11 N·m on tau_des at step 330, issue #19). The comparison is therefore physical, not
bitwise: every field to 1e-8 of its value plus 1e-8 of the field's largest magnitude over
the run (the floor for values crossing zero), and the (step, joint, direction) where a
fatigued bound binds (|tau_cmd| within BIND_MARGIN of it) matched exactly. Bit-identity
holds only between runs on one machine (graph = composed = in process, re-run from a bag:
test_launcher.py, test_rerun.py).

test/data/golden_loop.npz was recorded with the code before the controller was
restructured (commit bf29684, issue #9), then again when the strength table was rebuilt
from published norms (issue #10: Γ_max changes, so every trajectory does), by running
this file as a script::

    PYTHONPATH=. python test/test_golden_loop.py

The run is config/reference.yaml with the shoulder's 3CC rates F and R scaled by 100 and
the push started at 0.2 s. The imposed internal-rotation bound binds at steps 214-254 and
304-341 (the adduction bound's floor stays above its demand): the first 214 steps take the
path where the constrained controller keeps the nominal optimum, the binding ones re-solve
the LQP with the fatigued bounds. Regenerated on 2026-12-18 for the subtalar row rebuilt from
Kruger et al. 1995 (only the subtalar Γ_max columns changed), then again the same day when the
shoulder-rotation rows were rebuilt from an isometric norm with SDs (Γ_max of arm_rot_r at the
start 49.3 → 44.2 N·m: the bound binds from step 214 instead of 275, so every trajectory
changes from there) together with the girdle, hip-rotation, trunk and shoulder-extension rows
(Γ_max columns only). Regenerate it only when a change is meant to alter the trajectories,
and say so in the commit.
"""
from pathlib import Path

import numpy as np

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.fatigue import DEFAULT_GROUPS
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden_loop.npz"
SPEEDUP = 100.0
OVERRIDES = {"sim.duration": 3.5, "perturbations.push.start": 0.2,
             "fatigue.groups.shoulder.F": DEFAULT_GROUPS["shoulder"][0] * SPEEDUP,
             "fatigue.groups.shoulder.R": DEFAULT_GROUPS["shoulder"][1] * SPEEDUP}
FIELDS = ("q", "qd", "base", "tau_des", "max_torque", "fatigued_max_torque", "tau_cmd")
RTOL = 1e-8
"""Cross-machine tolerance, relative to the value and to the field's scale (see module doc)."""
BIND_MARGIN = 1e-6
"""N·m: tau_cmd this close to a fatigued bound binds it. The bounded LQP meets an active bound
to ~1e-14 here, and the closest unbound command of the run is 1.2e-2 N·m from its bound."""


def record() -> dict:
    """Per-step arrays of FIELDS (steps, ...) of the golden scenario."""
    steps = list(Loop(Scenario.from_file(CONFIG, OVERRIDES)).run())
    return {f: np.array([getattr(s, f) for s in steps]) for f in FIELDS}


def binding(run) -> set[tuple[int, int, int]]:
    """(step, coordinate, direction 0 positive / 1 negative) where tau_cmd meets its fatigued bound."""
    bound = run["fatigued_max_torque"]
    margin = np.stack([bound[..., 0] - run["tau_cmd"], bound[..., 1] + run["tau_cmd"]], axis=-1)
    return {tuple(int(i) for i in idx) for idx in np.argwhere(margin <= BIND_MARGIN)}


def test_the_loop_reproduces_the_golden_run():
    golden = np.load(GOLDEN)
    run = record()
    rot = names.COORDINATES.index("arm_rot_r")
    # the recording crosses the binding of the imposed bound (else it would prove half)
    bound = binding(golden)
    assert {j for _, j, _ in bound} == {rot}
    steps = {k for k, _, _ in bound}
    assert min(steps) == 214 and set(range(215, 250)) <= steps and set(range(305, 340)) <= steps
    assert binding(run) == bound, f"bound binds at {sorted(binding(run) ^ bound)[:5]} in one run only"
    for f in FIELDS:
        assert run[f].shape == golden[f].shape, f
        allowed = RTOL * (np.abs(golden[f]) + np.abs(golden[f]).max())
        excess = (np.abs(run[f] - golden[f]) / allowed).reshape(len(run[f]), -1).max(axis=1)
        worst = int(excess.argmax())
        diff = np.abs(run[f][worst] - golden[f][worst]).max()
        assert excess[worst] <= 1.0, f"{f}: differs by {diff:.3g} at step {worst} ({excess[worst]:.3g} x the tolerance)"


if __name__ == "__main__":
    np.savez_compressed(GOLDEN, **record())
    print(f"wrote {GOLDEN} ({GOLDEN.stat().st_size} bytes)")
