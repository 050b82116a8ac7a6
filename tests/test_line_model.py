"""The line models: material damping, the capped damper, the load gauge, and convergence in the bead count."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tether_env as te
from agents import bead_count
from tether_env import physics as dyn
from tether_env.params import LineModel
from tether_env.units import POUND_FORCE_N

NO_DRAG_NO_GRAVITY = te.Environment(aerodynamic_drag=False, gravity_ft_s2=0.0)


def with_model(scenario: te.Scenario, model: LineModel) -> te.Scenario:
    return scenario.replace(tether=replace(scenario.tether, model=model))


def short_line(n_beads: int, model: LineModel) -> te.Scenario:
    """A 100 ft line between a 200 lbf lead and a 20 lbf follower, no drag, no gravity."""
    scenario = te.Scenario(
        n_beads=n_beads,
        lead=te.LeadParams(weight_lbf=200.0),
        mass_ratio=0.1,
        tether=te.TetherParams(length_ft=100.0, model=model),
        environment=NO_DRAG_NO_GRAVITY,
    )
    return scenario


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"damping_reference_beads": 1}, "line_model.damping_reference_beads"),
        ({"damping_reference_beads": 50.5}, "line_model.damping_reference_beads"),
        ({"damper_cap": -1.0}, "line_model.damper_cap"),
        ({"damper_cap": math.nan}, "line_model.damper_cap"),
        ({"load_gauge_ft": -1.0}, "line_model.load_gauge_ft"),
    ],
)
def test_bad_line_model_raises_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        LineModel(**kwargs)
    with pytest.raises(ValueError, match=r"tether\.model"):
        te.TetherParams(model="material")  # type: ignore[arg-type]


def test_per_element_is_the_default_and_the_material_model_keeps_the_dashpot_at_the_paper_count():
    assert te.TetherParams().model == LineModel.per_element()
    paper = te.Scenario()
    p_element = dyn.pack(paper, 1e-4)
    p_material = dyn.pack(with_model(paper, LineModel.material()), 1e-4)
    assert p_material[dyn.P_DAMPING] == pytest.approx(p_element[dyn.P_DAMPING], rel=1e-12)
    assert p_material[dyn.P_GAUGE_ELEMENTS] == p_element[dyn.P_GAUGE_ELEMENTS] == 1
    assert math.isinf(p_element[dyn.P_DAMPER_CAP]) and p_material[dyn.P_DAMPER_CAP] == 1.0
    material_damping = []  # c l [N s]
    for n in (25, 100, 200, 400):
        p = dyn.pack(with_model(paper.replace(n_beads=n), LineModel.material()), 1e-4)
        material_damping.append(p[dyn.P_DAMPING] * p[dyn.P_ELEMENT_LENGTH])
        assert p[dyn.P_GAUGE_ELEMENTS] == max(1, round((n + 1) / 101))
        q = dyn.pack(paper.replace(n_beads=n), 1e-4)  # per element: c the same at every count
        assert q[dyn.P_DAMPING] == pytest.approx(p_element[dyn.P_DAMPING], rel=1e-12)
    np.testing.assert_allclose(material_damping, material_damping[0], rtol=1e-12)


@settings(max_examples=30, deadline=None)
@given(n_beads=st.integers(min_value=2, max_value=8), data=st.data())
def test_material_tension_is_kelvin_voigt_with_the_damper_between_minus_and_plus_the_spring(n_beads, data):
    model = LineModel(damping_reference_beads=2, damper_cap=1.0)  # a strong dashpot, so the cap acts
    scenario = short_line(n_beads, model)
    h = 0.5 * dyn.stable_step(scenario)
    sim = te.Deployment(scenario, record_interval_s=h)
    n_el = n_beads + 1
    strains = st.floats(-0.5, 0.01).filter(lambda e: abs(e) > 1e-6)
    strain = np.array(data.draw(st.lists(strains, min_size=n_el, max_size=n_el)))
    vel = np.array(data.draw(st.lists(st.floats(-20.0, 20.0), min_size=3 * (n_el + 1), max_size=3 * (n_el + 1))))
    vel = vel.reshape(n_el + 1, 3)
    l_el = sim.params[dyn.P_ELEMENT_LENGTH]
    seg = np.zeros((n_el, 3))
    seg[:, 0] = l_el * (1.0 + strain)
    pos = np.concatenate([np.zeros((1, 3)), np.cumsum(seg, axis=0)]) + np.array([0.0, 0.0, -3000.0])
    sim.reset(pos, vel)
    sim.advance(sim.dt)
    tension = sim.result().element_tension_lbf[1] * POUND_FORCE_N
    dl = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    rate = np.diff(vel, axis=0)[:, 0]
    spring = sim.params[dyn.P_EA] / l_el * (dl - l_el)
    damper = np.minimum(sim.params[dyn.P_DAMPING] * rate, spring)
    expected = np.where(dl >= l_el, np.maximum(0.0, spring + damper), 0.0)
    np.testing.assert_allclose(tension, expected, rtol=1e-9, atol=1e-9)
    assert np.all(tension <= 2.0 * np.maximum(spring, 0.0) + 1e-9)


def test_the_load_is_the_largest_mean_tension_over_the_gauge():
    model = LineModel(load_gauge_ft=4 * 100.0 / 40)  # 4 elements of a 39-bead line
    scenario = short_line(39, model)
    assert dyn.pack(scenario, 1.0)[dyn.P_GAUGE_ELEMENTS] == 4
    sim = te.Deployment(scenario, record_interval_s=0.5 * dyn.stable_step(scenario))
    l_el = sim.params[dyn.P_ELEMENT_LENGTH]
    rng = np.random.default_rng(3)
    seg = np.zeros((40, 3))
    seg[:, 0] = l_el * (1.0 + rng.uniform(-2e-3, 4e-3, 40))  # some slack, some taut
    pos = np.concatenate([np.zeros((1, 3)), np.cumsum(seg, axis=0)])
    pos[:, 2] = -3000.0
    sim.reset(pos, np.zeros_like(pos))
    sim.advance(sim.dt)
    result = sim.result()
    tension = result.element_tension_lbf[1]
    means = np.convolve(tension, np.ones(4) / 4, mode="valid")
    assert result.interval_max_tension_lbf[1] == pytest.approx(means.max(), rel=1e-12)
    assert result.interval_max_tension_lbf[1] < tension.max()


def test_the_accelerometer_reads_through_a_first_order_filter_settled_at_the_first_step():
    """Reading k: r_k = r_{k-1} + gain (a_k - r_{k-1}), gain = 1 - exp(-dt / tau), and r_1 = a_1."""
    raw = short_line(4, LineModel.per_element())
    filtered = raw.replace(follower=replace(raw.follower, accelerometer_time_constant_s=0.002))
    with pytest.raises(ValueError, match=r"follower\.accelerometer_time_constant_s"):
        te.FollowerParams(accelerometer_time_constant_s=-1.0)
    readings = []
    for scenario in (raw, filtered):
        sim = te.Deployment(scenario, record_interval_s=0.5 * dyn.stable_step(scenario))
        l_el = sim.params[dyn.P_ELEMENT_LENGTH]
        pos = np.zeros((6, 3))
        pos[:, 0] = l_el * (1.0 + 1e-3) * np.arange(6)  # stretched, at rest: the follower element pulls
        pos[:, 2] = -3000.0
        sim.reset(pos, np.zeros_like(pos))
        steps = []
        for _ in range(3):
            sim.advance(sim.dt)
            steps.append(sim.sc[dyn.S_ACCEL])
        readings.append(steps)
        gain = sim.params[dyn.P_SENSOR_GAIN]
    assert gain == pytest.approx(1.0 - math.exp(-sim.dt / 0.002), rel=1e-12)
    (a1, a2, a3), (r1, r2, r3) = readings
    assert a2 != a1 and r1 == a1
    assert r2 == pytest.approx(r1 + gain * (a2 - r1), rel=1e-12)
    assert r3 == pytest.approx(r2 + gain * (a3 - r2), rel=1e-12)
    assert dyn.pack(raw, 1e-4)[dyn.P_SENSOR_GAIN] == 1.0


def snap_peak(n_beads: int, model: LineModel, speed_fps: float = 50.0) -> float:
    """Peak tension [lbf] after the follower of a straight, unstretched line starts away from it at ``speed_fps``."""
    scenario = short_line(n_beads, model)
    sim = te.Deployment(scenario, record_interval_s=0.001)
    l_el = sim.params[dyn.P_ELEMENT_LENGTH]
    pos = np.zeros((n_beads + 2, 3))
    pos[:, 0] = l_el * np.arange(n_beads + 2)
    pos[:, 2] = -3000.0
    vel = np.zeros_like(pos)
    vel[-1, 0] = speed_fps * 0.3048
    sim.reset(pos, vel)
    sim.advance(0.006)  # before the wave, 7 ms from end to end, doubles on the heavy lead
    return float(sim.result().interval_max_tension_lbf.max())


def test_a_snap_stays_near_the_wave_impedance_jump_whatever_the_element_length():
    """A line end jerked at v: an elastic continuous line's tension jumps by Z v, Z = sqrt(EA mu).

    With the damper capped at the spring force the front's foot is a spring of twice the
    stiffness, so the jump tends to sqrt(2) Z v as the elements shrink; without the cap the
    dashpot's c v grows as 1 / l.
    """
    scenario = short_line(10, LineModel.per_element())
    p = dyn.pack(scenario, 1.0)
    impedance_jump = math.sqrt(p[dyn.P_EA] * p[dyn.P_LINE_DENSITY]) * 50.0 * 0.3048 / POUND_FORCE_N
    material = LineModel(damping_reference_beads=10, damper_cap=1.0)
    peaks = [snap_peak(n, material) for n in (10, 40, 160)]  # 230, 314, 338 lbf
    assert 0.9 * impedance_jump < min(peaks) and max(peaks) < 1.6 * impedance_jump
    assert abs(peaks[2] - peaks[1]) < 0.1 * peaks[2]
    uncapped = LineModel(damping_reference_beads=10)  # c = BA / l pulls c v at once
    assert snap_peak(160, uncapped) > 3.0 * impedance_jump


CONVERGENCE_LAWS = ("none", "lrm", "llm:design_point", "taper:distribution")
"""The laws the acceptance holds to."""


def fly_counts(law: str, cases: list[tuple[str, te.Scenario]], beads: tuple[int, ...]) -> dict:
    return {
        (law, case, n): bead_count.fly("material", law, case, scenario, n) for case, scenario in cases for n in beads
    }


def assert_converged(rows: dict, law: str, coarse: int, fine: int, factor: float) -> None:
    c = bead_count.changes(rows, law, coarse, fine)
    for metric, tolerance in bead_count.TOLERANCE.items():
        assert c[metric] < factor * tolerance, (law, coarse, fine, metric, c[metric], c[f"{metric}_case"])


KNIFE_EDGE = pytest.mark.xfail(
    strict=True,
    reason="a knife-edge design: the LLM designed at 100 beads brings the line to full length at 0.03 ft/s there and "
    "at 3.65 and 4.48 ft/s at 200 and 400 beads, so its load moves 182, 206, 215 lbf (docs/convergence.md)",
)


@pytest.mark.slow
@pytest.mark.parametrize(
    "law", ["none", "lrm", pytest.param("llm:design_point", marks=KNIFE_EDGE), "taper:distribution"]
)
def test_the_material_line_converges_from_200_to_400_beads_at_the_design_point(law):
    assert_converged(fly_counts(law, bead_count.cases("design_point", None), (200, 400)), law, 200, 400, factor=2.0)


@pytest.mark.long
@pytest.mark.parametrize("law", CONVERGENCE_LAWS)
def test_the_material_line_converges_on_20_validation_scenarios(law):
    """The issue's acceptance line: hours on two cores, left out of the default run (``pytest -m long``)."""
    rows = fly_counts(law, bead_count.cases("validation", 20), (200, 400, 800))
    assert_converged(rows, law, 200, 400, factor=2.0)
    assert_converged(rows, law, 400, 800, factor=1.0)


@pytest.mark.parametrize("model", ["material", "per_element"])
def test_the_study_tables_in_the_docs_are_made_from_the_flights_on_file(model):
    out = Path(__file__).resolve().parent.parent / "docs" / "convergence"
    rows = bead_count.load_flights(bead_count.flights_path(out, model))
    assert rows, model
    stats = bead_count.summary(rows)
    assert (out / f"convergence_{model}.md").read_text() == bead_count.markdown(model, rows, stats)
    assert json.loads((out / f"convergence_{model}.json").read_text()) == json.loads(json.dumps(stats))


def test_a_study_design_is_made_once_at_its_count_and_kept(tmp_path, monkeypatch):
    law = bead_count.redesign("llm:design_point@25", "material", tmp_path)
    saved = json.loads(bead_count.designs_path(tmp_path, "material").read_text())["llm:design_point@25"]
    assert saved["n_beads"] == 25 and saved["converged"]
    assert law.design_parameters == (saved["r1"], saved["r2"])
    assert saved["objective_J"] < saved["initial_J"]

    def no_design(*args, **kwargs):
        raise AssertionError("a kept design is not made again")

    monkeypatch.setattr(bead_count.te, "design", no_design)
    assert bead_count.make_law("llm:design_point@25", "material", tmp_path).design_parameters == law.design_parameters


def test_a_case_label_names_its_scenario():
    from agents.scenarios import scenario_set

    assert bead_count.case("design_point") == te.Scenario()
    assert bead_count.case("validation:3") == scenario_set("validation", first=4)[3]
