"""The compiled physics back end against the python one, and both against MuJoCo.

All in one process, interleaved in chunks (a shared host's load changes hit every
contender alike); per contender the median of the chunk means of process CPU time:

1. The in-process loop (core/runtime/loop.py) on the reference scenario (config/reference.yaml, as
   shipped: standing, 15 N push, imposed fatigue): steps/s with ``physics.backend`` python
   and compiled. The controller, strength and fatigue are python in both.
2. Inside those loops, the physics step (``PhysicsStage.apply``: one ``Physics.step`` per
   10 ms of standing), both back ends; and the physics alone, replaying the python loop's
   commands from the standing start in each chunk, as MuJoCo runs (warm caches: no LQP
   between two steps).
3. MuJoCo on the same URDF (its ``<mujoco>`` compiler element, core/model/human.py), a free joint
   at the pelvis, a sphere of 1 mm at each of the 8 sole corners on a floor plane, timestep
   10 ms and 2 ms (one or five ``mj_step`` per 10 ms, ``--mujoco-substeps``; its default Euler
   integrator and Newton solver, pyramidal cone of the same friction), under the torques the
   python loop commanded at the same step plus a PD hold against the drift (implicit
   damping; computed outside the timed call): µs per 10 ms. The contact models differ
   (MuJoCo's soft constraints against the velocity-level contact problem), so this compares
   the cost of a step of comparable physics, not equal results.

    .venv/bin/python bench/bench_compiled_physics.py [--steps 400] [--chunk 50] [--mujoco-substeps 1 5]
"""
import argparse
import os
import sys
import time
from dataclasses import replace

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()   # as the nodes and the fatigue-dhm tools run (fatigue_dhm_ros/threads.py)

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from fatigue_dhm_ros.core.model import names  # noqa: E402
from fatigue_dhm_ros.core.model.contacts import build_contacts  # noqa: E402
from fatigue_dhm_ros.core.runtime.loop import Loop  # noqa: E402
from fatigue_dhm_ros.core.runtime.scenario import Scenario  # noqa: E402
from fatigue_dhm_ros.core.simulation.physics import Physics, PhysicsConfig  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..")
MJ_OMEGA = 10.0    # rad/s: the bandwidth of MuJoCo's PD hold against the drift


def load_text() -> str:
    """The host load at the start: 1-min load average over the cores."""
    return f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"


class LoopContender:
    """The loop of one back end; times the whole step and, inside it, the physics step."""

    def __init__(self, backend):
        sc = Scenario.from_file(os.path.join(ROOT, "config/reference.yaml"),
                                {"physics.backend": backend, "sim.duration": 1e4})
        self.loop = Loop(sc)
        assert self.loop.physics.physics.backend == backend, "the compiled core is not built (scripts/setup-venv)"
        self.physics_time = 0.0
        self.torques = []           # the commands, for MuJoCo to replay
        stage = self.loop.physics
        apply = stage.apply

        def timed_apply(tau):
            t = time.process_time()
            apply(tau)
            self.physics_time += time.process_time() - t
            self.torques.append(tau)
        stage.apply = timed_apply

    def run(self, n):
        """(CPU s per loop step, CPU s per physics step) over ``n`` steps."""
        self.physics_time = 0.0
        t = time.process_time()
        for _ in range(n):
            self.loop.step()
        return (time.process_time() - t) / n, self.physics_time / n


class PhysicsReplay:
    """One back end's Physics alone, as MuJoCo runs: each chunk from the standing start
    under the python loop's first ``n`` commands (for python: the very states of the loop)."""

    def __init__(self, backend, scenario, torques):
        self.scenario, self.backend, self.torques = scenario, backend, torques
        self.config = replace(scenario.config.physics, backend=backend)

    def run(self, n):
        sc = self.scenario
        physics = Physics(sc.human, self.config, sc.config.perturbation_schedule(), sc.q0, sc.v0)
        assert physics.backend == self.backend
        spent = 0.0
        for tau in self.torques[:n]:
            t = time.process_time()
            physics.step(tau)
            spent += time.process_time() - t
        return spent / n, spent / n


class MujocoContender:
    """mj_step of the same URDF standing on 8 corner spheres under the joint torques the
    python loop commanded at the same step (same URDF, same masses: they hold it up), plus a
    PD hold against the drift (implicit joint damping); the applied forces are computed
    outside the timed call."""

    def __init__(self, human, q0, friction, torques, substeps=1):
        self.mujoco = mujoco
        spec = mujoco.MjSpec.from_string(human.urdf)
        spec.option.timestep = 0.01 / substeps
        self.substeps = substeps
        spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
        spec.worldbody.first_body().add_freejoint()
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], friction=[friction, 0.005, 1e-4])
        for cid in build_contacts("sole_corners", human.model, q0).corner_ids:   # each corner frame: a URDF link
            spec.body(human.model.frames[cid].name).add_geom(
                type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.001, 0, 0], friction=[friction, 0.005, 1e-4])
        # PD at 10 rad/s on each joint's own inertia (diagonal of M at q0, the same URDF's)
        inertia = np.diag(pin.crba(human.model, human.model.createData(), q0))[human.coord_v_idx]
        self.kp = MJ_OMEGA ** 2 * inertia
        for c, d in zip(names.COORDINATES, 2.0 * MJ_OMEGA * inertia):
            spec.joint(c).damping = [d, 0.0, 0.0]            # implicit in MuJoCo's Euler step
        self.torques = torques
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        # addresses of the 36 coordinates, names.COORDINATES order
        self.qadr = np.array([self.model.joint(c).qposadr[0] for c in names.COORDINATES])
        self.vadr = np.array([self.model.joint(c).dofadr[0] for c in names.COORDINATES])
        self.qpos0 = np.zeros(self.model.nq)
        self.qpos0[:3] = q0[:3]
        self.qpos0[3:7] = [q0[6], q0[3], q0[4], q0[5]]         # (x, y, z, w) -> (w, x, y, z)
        self.qpos0[self.qadr] = q0[human.coord_q_idx]
        self.target = self.qpos0[self.qadr].copy()
        self.z0 = float(q0[2])
        self.contacts = []

    def run(self, n):
        """Each chunk from the standing start again, under the python loop's first ``n``
        commands (the loop runs its chunk first), so MuJoCo never drifts far."""
        mj, d, spent = self.mujoco, self.data, 0.0
        mj.mj_resetData(self.model, d)
        d.qpos[:] = self.qpos0
        mj.mj_forward(self.model, d)
        for tau in self.torques[:n]:
            d.qfrc_applied[self.vadr] = tau - self.kp * (d.qpos[self.qadr] - self.target)
            t = time.process_time()
            for _ in range(self.substeps):
                mj.mj_step(self.model, d)
            spent += time.process_time() - t
            self.contacts.append(d.ncon)
        return spent / n, spent / n

    def standing(self) -> str:
        return (f"pelvis at {self.data.qpos[2] / self.z0:.3f} of its start height at the end of a chunk, "
                f"{np.mean(self.contacts):.1f} contacts on average")


def interleave(contenders, steps, chunk):
    """{name: (median chunk mean of CPU s per step, the same of its physics)}, the contenders
    alternating chunk by chunk."""
    per = {name: [] for name in contenders}
    for _ in range(max(1, steps // chunk)):
        for name, c in contenders.items():
            per[name].append(c.run(chunk))
    return {name: tuple(float(x) for x in np.median(np.array(v), axis=0)) for name, v in per.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=400, help="steps per contender (default 400)")
    ap.add_argument("--chunk", type=int, default=50, help="steps per chunk of the interleaving")
    ap.add_argument("--no-mujoco", action="store_true", help="leave MuJoCo out")
    ap.add_argument("--mujoco-substeps", type=int, nargs="+", default=[1, 5],
                    help="MuJoCo steps per 10 ms, one contender each (timestep 10 ms / this; default 1 5)")
    args = ap.parse_args(argv)
    print(f"host: {load_text()} (start)")
    contenders = {b: LoopContender(b) for b in ("python", "compiled")}
    sc, torques = contenders["python"].loop.scenario, contenders["python"].torques
    for b in ("python", "compiled"):
        contenders[f"{b} alone"] = PhysicsReplay(b, sc, torques)
    if not args.no_mujoco:
        for n in args.mujoco_substeps:
            contenders[f"mujoco {n}"] = MujocoContender(sc.human, sc.q0, PhysicsConfig().friction, torques, n)
    res = interleave(contenders, args.steps, args.chunk)
    print(f"reference scenario, {args.steps} steps each, interleaved in chunks of {args.chunk}, CPU time "
          "(median of the chunk means):")
    for b in ("python", "compiled"):
        loop, phys = res[b]
        print(f"  loop, physics.backend {b:8s}: {1e3 * loop:6.3f} ms/step = {1 / loop:6.0f} steps/s; "
              f"its physics step {1e6 * phys:6.1f} µs per 10 ms")
    (lp, pp), (lc, pc) = res["python"], res["compiled"]
    print(f"  compiled against python: loop {lp / lc:.2f}x steps/s, physics step {pp / pc:.2f}x faster")
    pa, ca = res["python alone"][1], res["compiled alone"][1]
    print(f"  the physics alone (the loop's commands replayed, warm caches): python {1e6 * pa:6.1f} µs, "
          f"compiled {1e6 * ca:6.1f} µs per 10 ms: {pa / ca:.2f}x")
    for n in [] if args.no_mujoco else args.mujoco_substeps:
        pm = res[f"mujoco {n}"][1]
        print(f"  MuJoCo, {n} mj_step of {10 / n:g} ms per 10 ms: {1e6 * pm:6.1f} µs "
              f"({contenders[f'mujoco {n}'].standing()})")
        print(f"    time per 10 ms over MuJoCo's, physics alone: python {pa / pm:.2f}x, compiled {ca / pm:.2f}x "
              "(1.0 = as fast)")
    print(f"host: {load_text()} (end)")


if __name__ == "__main__":
    main()
