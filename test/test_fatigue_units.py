"""Muscle-group 3CC units (core/model/fatigue_units.py): the combined load against a hand
calculation, an unmapped configuration equal to the per-direction model of before, the
trapezius row against the endurance time it is fitted to, and the parameter errors."""
import math

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model import fatigue, names
from fatigue_dhm_ros.core.model.fatigue_units import direction_index

C = names.COORDINATES.index
DELTOID = {"fatigue.units.deltoid_r.directions": ["arm_flex_r+", "arm_add_r-"]}


def loads(**tl) -> np.ndarray:
    """(36, 2) TL with the given 'coordinate+'/'coordinate-' (written with _p/_n) entries."""
    out = np.zeros((36, 2))
    for key, v in tl.items():
        out.flat[direction_index(key[:-2] + ("+" if key.endswith("_p") else "-"))] = v
    return out


def test_a_unit_serving_two_directions_works_at_the_norm_of_their_loads():
    """TL_flex = 0.3, TL_abd = 0.4 -> TL_u = sqrt(0.09 + 0.16) = 0.5, and the unit's state is
    that of one 3CC unit under 0.5 (simulate_curve, the single-unit integrator), shared by both
    directions; a joined load above 1 is capped at 1."""
    m = fatigue.FatigueModel.from_params(DELTOID, dt=0.01)
    u = m.unit_names.index("deltoid_r")
    tl = loads(arm_flex_r_p=0.3, arm_add_r_n=0.4)
    for _ in range(500):
        m.step(tl)
    assert m.target_load[u] == pytest.approx(0.5, abs=1e-15)
    F, R, r = fatigue.DEFAULT_GROUPS["shoulder"]
    ref = fatigue.simulate_curve(F, R, r, 0.5, 5.0, 0.01)
    want = np.array([ref["MA"][-1], ref["MR"][-1], ref["MF"][-1]])
    st = m.state
    np.testing.assert_allclose(st[C("arm_flex_r"), 0], want, rtol=0, atol=1e-14)
    np.testing.assert_allclose(st[C("arm_add_r"), 1], want, rtol=0, atol=1e-14)
    gamma = np.full((36, 2), 80.0)
    tmax = m.fatigued_max_torque(gamma)
    assert tmax[C("arm_flex_r"), 0] == tmax[C("arm_add_r"), 1] == pytest.approx(80.0 * (1 - ref["MF"][-1]), abs=1e-12)
    # the other direction of each coordinate is a unit of its own, unloaded
    assert st[C("arm_flex_r"), 1].tolist() == [0.0, 1.0, 0.0] and tmax[C("arm_add_r"), 0] == 80.0
    m.step(loads(arm_flex_r_p=0.8, arm_add_r_n=0.9))
    assert m.target_load[u] == 1.0


def previous_model_states(flat, tl_sequence, dt=0.01):
    """The per-direction model as it was before the units: one ThreeCompartment of shape
    (36, 2) on the coordinates' group rows, driven by TL directly."""
    cfg = fatigue.FatigueConfig.from_params(flat)
    rows = np.array([cfg.groups[g] for g in cfg.group_of])
    u = fatigue.ThreeCompartment((36, 2), rows[:, 0:1], rows[:, 1:2], rows[:, 2:3], dt)
    out = []
    for tl in tl_sequence:
        u.step(tl)
        out.append(np.stack([u.ma, u.mr, u.mf], axis=-1))
    return out


def test_without_a_unit_map_every_direction_is_its_own_unit_bit_for_bit():
    rng = np.random.default_rng(3)
    seq = [rng.uniform(0.0, 0.6, (36, 2)) * (rng.random((36, 2)) < 0.7) for _ in range(300)]
    for flat in ({}, {"fatigue.units.elbow_flexors_r.directions": ["elbow_flex_r+"]}):
        m = fatigue.FatigueModel.from_params(flat, dt=0.01)
        for tl, want in zip(seq, previous_model_states({}, seq)):
            m.step(tl)
            assert np.array_equal(m.state, want)
            assert np.array_equal(m.capacity, 1.0 - want[..., 2])
    assert len(fatigue.FatigueModel.from_params({}, dt=0.01).unit_names) == 72


def test_the_upper_limb_preset_joins_the_deltoid_and_puts_the_girdle_on_the_trapezius_row():
    cfg = fatigue.FatigueConfig.from_params({"fatigue.unit_map": "upper_limb"})
    um = cfg.unit_map
    for side in names.SIDES:
        d = um.names.index(f"deltoid_ant_mid_{side}")
        assert {um.members[d][0], um.members[d][1]} == {direction_index(f"arm_flex_{side}+"),
                                                        direction_index(f"arm_add_{side}-")}
        assert um.rows[d] == "shoulder"
        t = um.names.index(f"upper_trapezius_{side}")
        assert um.members[t] == (direction_index(f"sc_elevation_{side}+"),) and um.rows[t] == "trapezius"
        assert um.rows[um.unit_of[direction_index(f"sc_elevation_{side}-")]] == "shoulder"   # not mapped
    assert len(um.names) == 72 - 4     # two joined pairs per side
    # a unit of one's own replaces the preset's of the same name
    own = fatigue.FatigueConfig.from_params({"fatigue.unit_map": "upper_limb",
                                             "fatigue.units.upper_trapezius_r.directions": ["sc_elevation_r+"],
                                             "fatigue.units.upper_trapezius_r.row": "trunk"}).unit_map
    assert own.rows[own.names.index("upper_trapezius_r")] == "trunk"


def test_the_trapezius_row_reproduces_the_endurance_time_it_is_fitted_to():
    """Hummel et al. 2005: isometric shoulder elevation at 30 % MVC held for 6 min (360 s);
    the row is the shoulder row with F, R divided by one factor (same fatigue threshold)."""
    F, R, _r = fatigue.DEFAULT_GROUPS["trapezius"]
    TL, ET = fatigue.TRAPEZIUS_ENDURANCE
    assert (TL, ET) == (0.30, 360.0)
    assert fatigue.endurance_time(F, R, TL) == pytest.approx(ET, rel=1e-3)
    # the simulated unit (recruitment lag included) fails within a second of it
    assert fatigue.simulated_endurance_time(F, R, TL, dt=0.01) == pytest.approx(ET, abs=1.0)
    Fs, Rs, _ = fatigue.DEFAULT_GROUPS["shoulder"]
    assert R / (F + R) == pytest.approx(Rs / (Fs + Rs), rel=1e-3)
    ratios = [fatigue.endurance_time(F, R, tl) / fatigue.endurance_time(Fs, Rs, tl) for tl in (0.126, 0.3, 0.7)]
    assert max(ratios) - min(ratios) < 1e-2 * ratios[0] and ratios[0] == pytest.approx(2.49, abs=0.01)


def test_the_population_spread_varies_the_trapezius_row():
    from fatigue_dhm_ros.core.model.population import apply_operator, sample

    op = sample(1, "female", seed=5)[0][0]
    flat = apply_operator({}, op)
    F, R, _ = fatigue.DEFAULT_GROUPS["trapezius"]
    e = op.endurance_factor("trapezius")
    assert e != 1.0
    assert flat["fatigue.groups.trapezius.F"] == pytest.approx(F / e) and flat["fatigue.groups.trapezius.R"] == \
        pytest.approx(R / e)


def test_an_imposed_coordinate_imposes_its_load_on_its_unit():
    m = fatigue.FatigueModel.from_params({**DELTOID, "fatigue.imposed.coordinates": ["arm_add_r"],
                                          "fatigue.imposed.load": 0.6}, dt=0.01)
    m.step(np.zeros((36, 2)))
    assert m.target_load[m.unit_names.index("deltoid_r")] == 0.6
    assert m.target_load[m.unit_names.index("arm_add_r+")] == 0.6


def test_a_direction_that_does_not_fatigue_adds_no_load_and_keeps_its_capacity():
    m = fatigue.FatigueModel.from_params({**DELTOID, "fatigue.coordinates": ["arm_flex_r"]}, dt=0.01)
    for _ in range(100):
        m.step(loads(arm_flex_r_p=0.3, arm_add_r_n=0.4))
    assert m.target_load[m.unit_names.index("deltoid_r")] == pytest.approx(0.3)
    assert m.state[C("arm_add_r"), 1].tolist() == [0.0, 1.0, 0.0] and m.capacity[C("arm_add_r"), 1] == 1.0
    assert m.capacity[C("arm_flex_r"), 0] < 1.0


@pytest.mark.parametrize("flat,key", [
    ({"fatigue.units.u.directions": ["arm_flex_r"]}, "fatigue.units.u.directions"),
    ({"fatigue.units.u.directions": ["arm_bend_r+"]}, "fatigue.units.u.directions"),
    ({"fatigue.units.u.directions": []}, "fatigue.units.u.directions"),
    ({"fatigue.units.u.directions": ["arm_flex_r+"], "fatigue.units.u.row": "hip"}, "fatigue.units.u.row"),
    ({"fatigue.units.u.directions": ["arm_flex_r+"], "fatigue.units.v.directions": ["arm_flex_r+"]},
     "fatigue.units.v.directions"),
    ({"fatigue.unit_map": "upper_limb", "fatigue.units.u.directions": ["arm_add_r-"]}, "fatigue.units.u.directions"),
    ({"fatigue.units.u.directions": ["arm_flex_r+"], "fatigue.units.u.rows": "shoulder"}, "fatigue.units.u.rows"),
    ({"fatigue.unit_map": "arms"}, "fatigue.unit_map"),
    ({"fatigue.units.arm_flex_r+.directions": ["arm_flex_r+"]}, "fatigue.units.arm_flex_r+"),
])
def test_a_bad_unit_parameter_is_an_error_naming_the_key(flat, key):
    with pytest.raises(ParameterError, match=key.replace("+", r"\+")):
        fatigue.FatigueConfig.from_params(flat)


def test_sqrt_of_a_square_returns_the_load_for_a_single_direction_unit():
    """A one-direction unit carries TL unchanged (no square root), even far below 1e-154."""
    m = fatigue.FatigueModel.from_params(DELTOID, dt=0.01)
    tl = loads(elbow_flex_r_p=1e-200)
    m.step(tl)
    assert m.target_load[m.unit_names.index("elbow_flex_r+")] == 1e-200
    assert math.sqrt(1e-200 ** 2) != 1e-200     # (what the square root would have given)
