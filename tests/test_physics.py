"""Physics tests of the bead-chain kernel: exact solutions, conservation laws, invariants, convergence.

Every tolerance carries a comment with the reason for its size. Measured values quoted in
comments come from the package at the time these tests were written (2 CPU cores).

Frame of the kernel (see :mod:`tether_env.physics`): SI, x downrange, y lateral, z down,
node 0 the lead, node n the follower; element i joins nodes i and i + 1.
"""

from __future__ import annotations

import functools
import importlib
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tether_env as te
from tether_env import laws
from tether_env import physics as dyn
from tether_env.metrics import compute_metrics
from tether_env.units import FOOT_M, POUND_FORCE_N

NO_DRAG = te.Environment(aerodynamic_drag=False)
NO_DRAG_NO_GRAVITY = te.Environment(aerodynamic_drag=False, gravity_ft_s2=0.0)


# ------------------------------------------------------------------------------ helpers


def constant_cd_lead(cd: float) -> te.LeadParams:
    """The default lead with a Mach-independent drag coefficient."""
    return te.LeadParams(cd_mach=(0.0, 5.0), cd=(cd, cd))


def short_line_scenario(
    *,
    n_beads: int = 10,
    length_ft: float = 100.0,
    weight_per_length_lbf_ft: float = 0.01,
    damping_ratio: float = 0.3,
    environment: te.Environment = NO_DRAG,
    **changes: object,
) -> te.Scenario:
    """A short, coarse line (fast tests); the rest of the paper's case unchanged."""
    tether = te.TetherParams(
        length_ft=length_ft, weight_per_length_lbf_ft=weight_per_length_lbf_ft, damping_ratio=damping_ratio
    )
    return te.Scenario(n_beads=n_beads, tether=tether, environment=environment, **changes)  # type: ignore[arg-type]


def n_nodes(scenario: te.Scenario) -> int:
    return scenario.n_beads + 2


def deployed_masses(sim: te.Deployment) -> np.ndarray:
    """Node masses of the fully deployed line (``reset`` to a deployed state first)."""
    zeros = np.zeros((sim.n_nodes, 3))
    sim.reset(zeros, zeros)
    return sim.node_masses_kg()


def static_element_tensions(sim: te.Deployment, masses: np.ndarray) -> np.ndarray:
    """Tension [N] of each element of a vertical line hanging at rest: the weight below it."""
    weight_below = np.cumsum(masses[::-1])[::-1] * sim.params[dyn.P_GRAVITY]  # [j]: nodes j..n
    return weight_below[1:]  # element i carries nodes i + 1 .. n


def hanging_arc_lengths(sim: te.Deployment, masses: np.ndarray) -> np.ndarray:
    """Distance of every node from the lead along a line stretched to its static strain [m]."""
    p = sim.params
    k = p[dyn.P_EA] / p[dyn.P_ELEMENT_LENGTH]
    lengths = p[dyn.P_ELEMENT_LENGTH] + static_element_tensions(sim, masses) / k
    return np.concatenate([[0.0], np.cumsum(lengths)])


def straight_state(sim: te.Deployment, strain: float, z0: float = -5000.0) -> tuple[np.ndarray, np.ndarray]:
    """Positions of a straight line along x, every element at ``strain``, and zero velocities."""
    s = np.arange(sim.n_nodes) * sim.params[dyn.P_ELEMENT_LENGTH] * (1.0 + strain)
    pos = np.zeros((sim.n_nodes, 3))
    pos[:, 0] = s
    pos[:, 2] = z0
    return pos, np.zeros_like(pos)


def deployed_energy(sim: te.Deployment) -> dict[str, float]:
    """Energy of a fully deployed line [J] and the power of its conservative forces [W].

    ``conservative_power`` is ``sum_j F_j . v_j`` with F the elastic and gravity forces: the
    semi-implicit Euler scheme conserves ``E + dt/2 * conservative_power`` (its shadow energy)
    to second order in dt, whereas ``E`` itself carries an O(dt) offset.
    """
    p = sim.params
    m = sim.node_masses_kg()
    pos, vel = sim.pos, sim.vel
    l_el = p[dyn.P_ELEMENT_LENGTH]
    k = p[dyn.P_EA] / l_el
    g = p[dyn.P_GRAVITY]
    seg = np.diff(pos, axis=0)
    dl = np.linalg.norm(seg, axis=1)
    stretch = np.maximum(dl - l_el, 0.0)
    tension = k * stretch
    force = np.zeros_like(pos)
    unit = seg / dl[:, None]
    force[:-1] += tension[:, None] * unit
    force[1:] -= tension[:, None] * unit
    force[:, 2] += m * g
    kinetic = 0.5 * float(np.sum(m * np.sum(vel**2, axis=1)))
    elastic = 0.5 * k * float(np.sum(stretch**2))
    gravity = -g * float(np.sum(m * pos[:, 2]))
    return {
        "kinetic": kinetic,
        "elastic": elastic,
        "gravity": gravity,
        "total": kinetic + elastic + gravity,
        "conservative_power": float(np.sum(force * vel)),
    }


def min_element_strain(sim: te.Deployment) -> float:
    """Smallest strain of the elements of a fully deployed line [-]."""
    dl = np.linalg.norm(np.diff(sim.pos, axis=0), axis=1)
    return float(dl.min() / sim.params[dyn.P_ELEMENT_LENGTH] - 1.0)


def internal_energy(sim: te.Deployment) -> float:
    """Kinetic energy relative to the centre of mass plus elastic energy [J]: the energy scale of the motion."""
    m = sim.node_masses_kg()
    v_cm = np.sum(m[:, None] * sim.vel, axis=0) / m.sum()
    kinetic = 0.5 * float(np.sum(m * np.sum((sim.vel - v_cm) ** 2, axis=1)))
    return kinetic + deployed_energy(sim)["elastic"]


def spinning_line(sim: te.Deployment, *, stretch_rate: float, translation=(150.0, 0.0, 20.0)) -> None:
    """Reset to a straight line along x, 0.1 % strain, translating, spinning and stretching smoothly.

    Rigid rotation about (0, 1, 0.3) rad/s through the centre of mass, plus an axial stretching
    mode ``v_x += stretch_rate * (x - x_cm)``.
    """
    masses = deployed_masses(sim)
    pos, vel = straight_state(sim, strain=1e-3)
    rel = np.zeros_like(pos)
    rel[:, 0] = pos[:, 0] - np.sum(masses * pos[:, 0]) / masses.sum()
    vel[:] = np.asarray(translation) + np.cross(np.array([0.0, 1.0, 0.3]), rel)
    vel[:, 0] += stretch_rate * rel[:, 0]
    sim.reset(pos, vel)


def deployment(law: str, n_beads: int = 100, step_scale: float = 1.0) -> te.DeploymentResult:
    """A release-to-impact run of the paper's case, with metrics (cached: several tests share runs)."""
    return _cached_deployment(law, int(n_beads), float(step_scale))


@functools.cache
def _cached_deployment(law: str, n_beads: int, step_scale: float) -> te.DeploymentResult:
    sim = te.Deployment(te.Scenario(n_beads=n_beads), law, step_scale=step_scale)
    sim.run_to_impact()
    result = sim.result()
    result.metrics.update(compute_metrics(result, None))
    return result


# ------------------------------------------------------------ 1. free fall, slack line


def equal_ballistic_free_fall_scenario(*, drag: bool) -> te.Scenario:
    """Vertical drop, constant air, constant C_D; follower and lead nodes with the same C_D A / m."""
    env = te.Environment(aerodynamic_drag=drag, air_density_slug_ft3=0.0023769, speed_of_sound_fps=1000.0)
    base = te.Scenario(drop_speed_fps=0.0, n_beads=5, lead=constant_cd_lead(1.0), environment=env)
    sim = te.Deployment(base)
    m = sim.node_masses_kg()  # release state: the lead carries the reel and the line
    ratio = sim.params[dyn.P_LEAD_AREA] * m[-1] / (sim.params[dyn.P_FOLLOWER_AREA] * m[0])
    return base.replace(drag_ratio=ratio)


def test_free_fall_with_drag_matches_tanh_solution_and_line_stays_slack() -> None:
    scenario = equal_ballistic_free_fall_scenario(drag=True)
    sim = te.Deployment(scenario)
    p = sim.params
    m = sim.node_masses_kg()
    g = p[dyn.P_GRAVITY]
    rho = p[dyn.P_CONST_DENSITY]
    cd = 1.0
    v_t_lead = math.sqrt(2.0 * m[0] * g / (rho * p[dyn.P_LEAD_AREA] * cd))
    v_t_follower = math.sqrt(2.0 * m[-1] * g / (rho * p[dyn.P_FOLLOWER_AREA] * cd * p[dyn.P_DRAG_RATIO]))
    assert v_t_follower == pytest.approx(v_t_lead, rel=1e-12)  # same ballistic coefficient by construction
    sim.advance(20.0)  # g t / v_t = 0.67 at the end: well into the nonlinear part of tanh
    r = sim.result()
    t = r.time_s[1:]
    v_exact = v_t_lead * np.tanh(g * t / v_t_lead)
    fall_exact = v_t_lead**2 / g * np.log(np.cosh(g * t / v_t_lead))
    z0 = -scenario.release_altitude_ft * FOOT_M
    # first-order global error of the scheme: the velocity error is at most g dt t here
    # (measured 0.007 g dt t); the position carries the semi-implicit offset g dt t / 2 on top
    # (measured 0.500 g dt t), so both are bounded by 1 * g dt t.
    bound = g * sim.dt * t
    nodes = ((r.lead_position_ft, r.lead_velocity_fps), (r.follower_position_ft, r.follower_velocity_fps))
    for pos_ft, vel_ft in nodes:
        speed = np.linalg.norm(vel_ft[1:], axis=1) * FOOT_M
        fall = pos_ft[1:, 2] * FOOT_M - z0
        assert np.all(np.abs(speed - v_exact) <= bound)
        assert np.all(np.abs(fall - fall_exact) <= bound)
        assert np.all(pos_ft[:, :2] == 0.0)  # a vertical drop stays vertical
    # equal ballistic coefficients: the nodes move together, so the line never tightens. Rounding
    # of C_D A / m could part them by a few ulps of z (1e-12 m), hence 1e-6 m and 1e-6 lbf
    # rather than exact zeros (measured: exactly 0).
    separation = np.linalg.norm(r.follower_position_ft - r.lead_position_ft, axis=1) * FOOT_M
    assert separation.max() < 1e-6
    assert r.element_tension_lbf.max() < 1e-6
    assert r.payout_ft.max() < 1e-6


def test_free_fall_without_drag_has_exact_semi_implicit_euler_offset_and_zero_tension() -> None:
    scenario = equal_ballistic_free_fall_scenario(drag=False)
    sim = te.Deployment(scenario)
    g = sim.params[dyn.P_GRAVITY]
    z0 = -scenario.release_altitude_ft * FOOT_M
    sim.advance(20.0)
    r = sim.result()
    t = r.time_s[1:]
    # v_k = k g dt and z_k = z0 + g dt^2 k (k + 1) / 2 exactly: z = z0 + g t^2 / 2 + g dt t / 2
    expected_fall = 0.5 * g * t**2 + 0.5 * g * sim.dt * t
    for pos_ft in (r.lead_position_ft, r.follower_position_ft):
        fall = pos_ft[1:, 2] * FOOT_M - z0
        # 1e-9 relative, plus the rounding of z itself: up to one ulp of z (9e-13 m at 7.6 km) per
        # step, which dominates in the first records where the fall is only 1e-4 m (measured: the
        # error is 0.21 of that rounding allowance at worst, 1.2e-13 relative at 20 s)
        rounding = np.spacing(abs(z0)) * t / sim.dt
        assert np.all(np.abs(fall - expected_fall) <= 1e-9 * expected_fall + rounding)
    assert np.all(r.element_tension_lbf == 0.0)  # identical motion: the line never stretches
    assert np.all(r.payout_ft == 0.0)


# ------------------------------------------------------------------------ 2. pendulum


def pendulum(
    theta_deg: float = 5.0, duration_s: float = 25.0, *, step_scale: float = 1.0
) -> tuple[te.Deployment, np.ndarray, np.ndarray]:
    """Fixed lead, drag off, 100 ft line of 10 light beads, heavy follower, released at rest at an angle.

    Returns the simulator (advanced by ``duration_s``), the node masses and their static distances
    from the pivot.
    """
    scenario = short_line_scenario(drop_speed_fps=0.0, weight_per_length_lbf_ft=1e-4)
    sim = te.Deployment(scenario, lead_prescribed=True, step_scale=step_scale)
    masses = deployed_masses(sim)
    r = hanging_arc_lengths(sim, masses)  # pre-stretched to the static (vertical) strain
    theta = math.radians(theta_deg)
    pos = np.zeros((sim.n_nodes, 3))
    pos[:, 0] = r * math.sin(theta)
    pos[:, 2] = -1000.0 + r * math.cos(theta)
    sim.reset(pos, np.zeros_like(pos))
    sim.advance(duration_s)
    return sim, masses, r


def test_pendulum_period_matches_compound_pendulum_and_length_is_constant() -> None:
    theta = math.radians(5.0)
    sim, masses, r = pendulum(5.0, 25.0)
    res = sim.result()
    x = (res.follower_position_ft[:, 0] - res.lead_position_ft[:, 0]) * FOOT_M
    t = res.time_s
    i = np.nonzero(np.sign(x[1:]) != np.sign(x[:-1]))[0]
    crossings = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    assert len(crossings) >= 5  # >= 2 full periods between the first and the last crossing
    period = 2.0 * float(np.polyfit(np.arange(len(crossings)), crossings, 1)[0])
    g = sim.params[dyn.P_GRAVITY]
    inertia = float(np.sum(masses[1:] * r[1:] ** 2))
    static_moment = float(np.sum(masses[1:] * r[1:]))
    compound = 2.0 * math.pi * math.sqrt(inertia / (g * static_moment))
    # 0.5 %: the small-angle compound period ignores the finite-amplitude lengthening
    # (theta^2 / 16 = 0.05 % at 5 deg) and the line's flexibility (line mass 5e-4 of the
    # follower's); measured 0.048 %.
    assert period == pytest.approx(compound, rel=5e-3)
    # with the finite-amplitude factor (1 + theta^2 / 16) the remaining error is the line's
    # flexibility and the record sampling of the crossings: 1e-4 (measured 1.9e-6).
    assert period == pytest.approx(compound * (1.0 + theta**2 / 16.0), rel=1e-4)
    distance = np.linalg.norm(res.follower_position_ft - res.lead_position_ft, axis=1) * FOOT_M
    # the static strain is 3e-4 and the swing changes the tension by ~1 % of that: 1e-4 (the
    # brief's 0.1 % is looser); measured max/min - 1 = 5.9e-6.
    assert distance.max() / distance.min() - 1.0 < 1e-4
    assert distance[0] == pytest.approx(r[-1], rel=1e-12)


# ---------------------------------------------------------------------- 3. hanging line


@pytest.mark.parametrize("damping_ratio", [0.3, 0.0])
def test_hanging_line_in_static_shape_stays_at_rest(damping_ratio: float) -> None:
    scenario = short_line_scenario(drop_speed_fps=0.0, damping_ratio=damping_ratio)
    sim = te.Deployment(scenario, lead_prescribed=True)
    masses = deployed_masses(sim)
    pos = np.zeros((sim.n_nodes, 3))
    pos[:, 2] = -1000.0 + hanging_arc_lengths(sim, masses)
    sim.reset(pos, np.zeros_like(pos))
    sim.advance(1.0)
    # 1e-6 m: the exact static shape is an equilibrium up to rounding (forces ~ k * 1e-13 m);
    # measured 0 (damped) and 7e-12 m (undamped).
    assert np.abs(sim.pos - pos).max() < 1e-6
    tensions_n = sim.result().element_tension_lbf[-1] * POUND_FORCE_N
    weight_below_lead = float(masses[1:].sum()) * sim.params[dyn.P_GRAVITY]
    # 1e-6 relative: rounding only (measured 4e-12 damped, 4e-9 undamped)
    assert tensions_n[0] == pytest.approx(weight_below_lead, rel=1e-6)
    np.testing.assert_allclose(tensions_n, static_element_tensions(sim, masses), rtol=1e-6)


# ------------------------------------------------------------------ 4. energy, lossless


@pytest.mark.parametrize("gravity_on", [True, False])
def test_energy_is_conserved_without_drag_and_damping(gravity_on: bool) -> None:
    environment = NO_DRAG if gravity_on else NO_DRAG_NO_GRAVITY
    scenario = short_line_scenario(damping_ratio=0.0, environment=environment)
    sim = te.Deployment(scenario)
    spinning_line(sim, stretch_rate=0.01)  # small enough that the spin keeps every element taut
    e0 = deployed_energy(sim)
    scale = internal_energy(sim)  # 4550 J; the translation's 1e7 J would hide any error
    mass = sim.node_masses_kg().sum()
    g = sim.params[dyn.P_GRAVITY]
    raw_dev = shadow_dev = 0.0
    min_strain = math.inf
    for _ in range(300):  # 3 s: half a turn of the line, ~15 periods of its axial mode
        sim.advance(0.01)
        e = deployed_energy(sim)
        # the free fall of the centre of mass gives E an exact offset of -M g^2 dt t / 2 (test 1)
        offset = -0.5 * mass * g * g * sim.dt * sim.time_s
        raw_dev = max(raw_dev, abs(e["total"] - e0["total"] - offset))
        shadow = e["total"] + 0.5 * sim.dt * e["conservative_power"]
        shadow_dev = max(shadow_dev, abs(shadow - e0["total"] - 0.5 * sim.dt * e0["conservative_power"]))
        min_strain = min(min_strain, min_element_strain(sim))
    assert min_strain > 0.0  # the set-up keeps the line taut (measured min strain 7e-4)
    # E itself oscillates by O(dt) around its conserved value (symplectic Euler: no drift):
    # 1e-4 of the internal energy (measured 8.9e-6 without gravity, same with it after the offset).
    assert raw_dev < 1e-4 * scale
    # the shadow energy E + dt/2 F.v is conserved to O(dt^2): 1e-6 (measured 4.0e-8).
    assert shadow_dev < 1e-6 * scale


# ------------------------------------------------------------- 5. energy balance, lossy


def worst_energy_balance(sim: te.Deployment, works: tuple[int, ...]) -> float:
    """Largest |shadow energy lost - booked works| [J] over 3 s of a deployed line that goes slack.

    ``works`` are the scalar-state indices of the dissipations booked by the kernel.
    """
    e0 = deployed_energy(sim)
    h0 = e0["total"] + 0.5 * sim.dt * e0["conservative_power"]
    worst = 0.0
    min_strain = math.inf
    for _ in range(300):
        sim.advance(0.01)
        e = deployed_energy(sim)
        lost = h0 - e["total"] - 0.5 * sim.dt * e["conservative_power"]
        worst = max(worst, abs(lost - sum(sim.sc[w] for w in works)))
        min_strain = min(min_strain, min_element_strain(sim))
    assert min_strain < 0.0  # some element went slack during the run
    return worst


def test_energy_lost_equals_drag_and_damping_work() -> None:
    env = te.Environment(air_density_slug_ft3=0.0015, speed_of_sound_fps=1000.0)
    scenario = short_line_scenario(environment=env)
    sim = te.Deployment(scenario)
    spinning_line(sim, stretch_rate=0.1, translation=(50.0, 0.0, 10.0))  # slack-taut cycles
    worst = worst_energy_balance(sim, (dyn.S_W_DRAG, dyn.S_W_DAMP))
    dissipated = sim.sc[dyn.S_W_DRAG] + sim.sc[dyn.S_W_DAMP]  # 3.3e4 J, mostly drag
    # the works are booked from the velocity at the start of each step, a first-order error;
    # 1e-3 of the dissipated energy (measured 1.2e-5; the brief's 1-2 % is looser).
    assert worst < 1e-3 * dissipated


def damping_only_balance_error(step_scale: float) -> tuple[float, float]:
    """Largest |E(0) - E(t) - W_damp| over 3 s of a slack-taut line, drag and gravity off; and W_damp."""
    scenario = short_line_scenario(environment=NO_DRAG_NO_GRAVITY)
    sim = te.Deployment(scenario, step_scale=step_scale)
    spinning_line(sim, stretch_rate=0.1, translation=(0.0, 0.0, 0.0))
    worst = worst_energy_balance(sim, (dyn.S_W_DAMP,))
    return worst, float(sim.sc[dyn.S_W_DAMP])


def test_energy_lost_equals_damping_work_and_the_error_is_first_order() -> None:
    err_1, w_damp = damping_only_balance_error(1.0)
    err_half, _ = damping_only_balance_error(0.5)
    assert w_damp > 10.0  # 18 J dissipated: the slack-taut cycles are really damped
    # the damper acts on the fastest bead modes, where omega dt ~ 1, so the start-of-step booking
    # of c s_dot^2 is a first-order error that is not small at the stable step: 3 % (measured
    # 1.2 %, then 0.53 % and 0.24 % at step scales 1/2 and 1/4).
    assert err_1 < 0.03 * w_damp
    # ... and it is a discretization error, not a bookkeeping bug: halving the step at least
    # nearly halves it (ratio measured 0.44; 0.6 leaves room for the O(dt^2) part).
    assert err_half < 0.6 * err_1


def release_energy(sim: te.Deployment) -> float:
    """Energy [J] of a release state before the first bead leaves: nodes, reel spin, exiting element, gravity."""
    p, sc = sim.params, sim.sc
    m = sim.node_masses_kg()
    assert int(sc[dyn.S_FIRST]) == sim.n_nodes - 1
    s, rate = sc[dyn.S_PAYOUT], sc[dyn.S_RATE]
    m_eff = 0.5 * (p[dyn.P_REEL_MASS] + p[dyn.P_LINE_DENSITY] * (p[dyn.P_LINE_LENGTH] - s))
    dl = float(np.linalg.norm(sim.pos[-1] - sim.pos[0]))
    k_exit = p[dyn.P_EA] / max(s, p[dyn.P_MIN_EXIT_LENGTH])
    elastic = 0.5 * k_exit * (dl - s) ** 2 if dl >= s else 0.0
    kinetic = 0.5 * float(np.sum(m * np.sum(sim.vel**2, axis=1))) + 0.5 * m_eff * rate**2
    return kinetic + elastic - p[dyn.P_GRAVITY] * float(np.sum(m * sim.pos[:, 2]))


@pytest.mark.parametrize("law", [te.ConstantBrake(50.0), te.LRM()], ids=["constant50", "lrm"])
def test_energy_balance_with_brake_before_the_first_bead_release(law: te.ReelLaw) -> None:
    # n_beads = 2: no bead leaves the reel before 1.5 element lengths (50 ft) of pay-out; a
    # very light line makes the reel's loss of line mass (1/4 mu s_dot^3, not booked) negligible.
    scenario = short_line_scenario(n_beads=2, weight_per_length_lbf_ft=1e-4, environment=te.Environment())
    sim = te.Deployment(scenario, law)
    p = sim.params
    mass = sim.node_masses_kg().sum()
    g = p[dyn.P_GRAVITY]
    e0 = release_energy(sim)
    paid_out_strain_energy = 0.0
    worst = 0.0
    while True:
        s = sim.sc[dyn.S_PAYOUT]
        dl = float(np.linalg.norm(sim.pos[-1] - sim.pos[0]))
        sim.advance(sim.dt)
        if int(sim.sc[dyn.S_FIRST]) < sim.n_nodes - 1:
            break
        if s > p[dyn.P_MIN_EXIT_LENGTH] and dl > s:
            # the exiting element's energy EA (dl - s)^2 / (2 s) falls by T + EA eps^2 / 2 per metre
            # paid out while the reel only takes T: the stretched line paid out carries EA eps^2 / 2
            # (a model term, O(eps) = 1e-3 of the brake work); booked here explicitly.
            paid_out_strain_energy += 0.5 * p[dyn.P_EA] * ((dl - s) / s) ** 2 * (sim.sc[dyn.S_PAYOUT] - s)
        offset = 0.5 * mass * g * g * sim.dt * sim.time_s  # the exact free-fall offset of the scheme (test 1)
        lost = e0 - release_energy(sim) - offset
        works = (
            sim.sc[dyn.S_W_DRAG] + sim.sc[dyn.S_W_DAMP] + sim.sc[dyn.S_W_BRAKE] + paid_out_strain_energy
            - sim.sc[dyn.S_W_RECOIL]  # the recoil of the paid-out line, mu s_dot^2, pushes the lead
        )
        worst = max(worst, abs(lost - works))
    w_brake = sim.sc[dyn.S_W_BRAKE]
    assert sim.sc[dyn.S_PAYOUT] >= 1.5 * p[dyn.P_ELEMENT_LENGTH]  # it ran to the first release
    assert w_brake > 1000.0  # 3.4 kJ (constant), 5.3 kJ (LRM): the brake matters
    # 1e-3 of the brake work (measured 1.4e-4 constant, 5.0e-5 LRM, halving with the step; without
    # the paid-out strain energy it would be 1.7e-4 / 5.2e-4 and would not shrink with dt).
    assert worst < 1e-3 * w_brake


# ------------------------------------------------------------------------ 6. momentum


def test_momentum_is_conserved_without_gravity_and_drag() -> None:
    sim = te.Deployment(short_line_scenario(environment=NO_DRAG_NO_GRAVITY))
    masses = deployed_masses(sim)
    pos, _ = straight_state(sim, strain=1e-3, z0=-3000.0)
    xi = pos[:, 0] / pos[-1, 0]
    vel = np.stack([100.0 + 3.0 * np.sin(np.pi * xi), 2.0 * np.cos(2.0 * np.pi * xi), 5.0 * xi**2], axis=1)
    sim.reset(pos, vel)
    p0 = np.sum(masses[:, None] * vel, axis=0)
    scale = float(np.sum(masses * np.linalg.norm(vel, axis=1)))
    for _ in range(200):  # 2 s, 8400 steps
        sim.advance(0.01)
        # 1e-10: equal and opposite element forces cancel up to rounding (measured 2.6e-15)
        np.testing.assert_allclose(np.sum(masses[:, None] * sim.vel, axis=0), p0, rtol=0.0, atol=1e-10 * scale)
    assert sim.sc[dyn.S_STEPS] > 1000


def test_momentum_through_bead_releases_is_the_recoil_of_the_paid_out_line() -> None:
    """Pay-out with releases, gravity and drag off: the only momentum change is the line's recoil.

    Lumped masses count the airborne line of the exiting element with the lead, while
    it moves at up to the reel-exit speed; a released bead carries that excess, which the
    lead has given away continuously as the recoil mu s_dot^2. So the lumped momentum
    never strays by more than about one bead's excess, and does not drift.
    """
    scenario = short_line_scenario(n_beads=20, length_ft=300.0, environment=NO_DRAG_NO_GRAVITY)
    sim = te.Deployment(scenario, "none")
    sim.vel[-1, 0] -= 60.0  # the follower starts 60 m/s behind the lead: the line pays out
    m0 = sim.node_masses_kg()
    p0 = np.sum(m0[:, None] * sim.vel, axis=0)
    worst = 0.0
    max_rate = 0.0
    for _ in range(100):
        sim.advance(0.02)
        m = sim.node_masses_kg()
        worst = max(worst, float(np.linalg.norm(np.sum(m[:, None] * sim.vel, axis=0) - p0)))
        max_rate = max(max_rate, sim.sc[dyn.S_RATE])
    releases = sim.sc[dyn.S_RELEASES]
    assert releases >= 5
    one_bead = sim.params[dyn.P_BEAD_MASS] * max_rate
    # 2 beads' excess momentum m_b s_dot: the airborne line is 0.5-1.5 elements long and its strain
    # waves move the excess between it and the beads (measured: a sawtooth between 0.7 and 1.7, no
    # drift over 20 releases); without the recoil the error would grow to releases * m_b s_dot = 20
    assert sim.locked and releases == scenario.n_beads
    assert worst < 2.0 * one_bead


def test_bead_release_does_not_jump_the_line_force() -> None:
    """The released bead splits the exiting element with strain and strain rate unchanged."""
    sim = te.Deployment(te.Scenario(n_beads=20), "none", record_interval_s=0.0005)
    assert sim.steps_per_record == 1  # a record every physics step
    sim.advance(3.0)
    r = sim.result()
    tension = r.reel_tension_lbf  # record k: computed at the start of the step that ends at record k
    releases = np.nonzero(np.diff(r.released_beads) > 0)[0] + 1
    assert releases.size >= 5
    for i in releases:
        before = np.max(np.abs(np.diff(tension[i - 5 : i + 1])))  # the last five steps before the release
        # across the release the exiting element's tension changes no more than in a step before it
        # (measured: the same 0.004 lbf per step; an impulsive recoil of the lead gave 0.14 lbf)
        assert abs(tension[i + 1] - tension[i]) <= 1.5 * before + 1e-9
        # and the element the bead leaves behind carries the same tension
        new_interior = r.element_tension_lbf[i + 1, r.scenario.n_beads + 1 - r.released_beads[i]]
        assert abs(new_interior - tension[i]) <= 1.5 * before + 1e-9


# ----------------------------------------------------------------- 7. tension never pushes


def test_nominal_deployment_tensions_are_non_negative_and_follower_element_goes_slack() -> None:
    result = deployment("none")
    assert result.snatch_time_s > 0.0
    assert np.all(result.element_tension_lbf >= 0.0)  # exact: a line cannot push
    assert np.all(result.interval_max_tension_lbf >= 0.0)
    after_snatch = result.time_s > result.snatch_time_s
    follower = result.follower_element_tension_lbf
    assert follower[after_snatch].max() > 100.0  # the snatch loads the follower element...
    # ... and the rebound unloads it completely (the paper's slack rebound; measured 77 records)
    assert np.any(follower[after_snatch] == 0.0)


@settings(max_examples=40, deadline=None)
@given(
    n_beads=st.integers(min_value=2, max_value=8),
    data=st.data(),
)
def test_element_tension_is_kelvin_voigt_clamped_at_zero(n_beads: int, data: st.DataObject) -> None:
    scenario = short_line_scenario(n_beads=n_beads, environment=NO_DRAG_NO_GRAVITY)
    h = 0.5 * dyn.stable_step(scenario)
    sim = te.Deployment(scenario, record_interval_s=h)  # one step per record: dt = h exactly
    assert sim.dt == h
    n_el = n_beads + 1
    # away from dl = l, where the damper term makes the tension jump (rounding decides the side)
    strains = st.floats(-0.5, 0.01).filter(lambda e: abs(e) > 1e-6)
    strain = np.array(data.draw(st.lists(strains, min_size=n_el, max_size=n_el)))
    angle = np.array(data.draw(st.lists(st.floats(-0.5, 0.5), min_size=n_el, max_size=n_el)))
    vel = np.array(data.draw(st.lists(st.floats(-20.0, 20.0), min_size=3 * (n_el + 1), max_size=3 * (n_el + 1))))
    vel = vel.reshape(n_el + 1, 3)
    l_el = sim.params[dyn.P_ELEMENT_LENGTH]
    direction = np.stack([np.cos(angle), np.sin(angle), 0.2 * angle], axis=1)  # a zigzag, mostly downrange
    seg = (l_el * (1.0 + strain) / np.linalg.norm(direction, axis=1))[:, None] * direction
    pos = np.concatenate([np.zeros((1, 3)), np.cumsum(seg, axis=0)]) + np.array([0.0, 0.0, -3000.0])
    sim.reset(pos, vel)
    sim.advance(sim.dt)
    tension = sim.result().element_tension_lbf[1] * POUND_FORCE_N  # from the initial state
    assert np.all(tension >= 0.0)
    dl = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    unit = np.diff(pos, axis=0) / dl[:, None]
    rate = np.sum(np.diff(vel, axis=0) * unit, axis=1)
    k = sim.params[dyn.P_EA] / l_el
    expected = np.where(dl >= l_el, np.maximum(0.0, k * (dl - l_el) + sim.params[dyn.P_DAMPING] * rate), 0.0)
    # 1e-9 relative (+1e-9 N): the same formula, evaluated in another order
    np.testing.assert_allclose(tension, expected, rtol=1e-9, atol=1e-9)
    assert np.all(tension[dl < l_el] == 0.0)  # a compressed element carries exactly nothing


# ------------------------------------------------------------------ 8. no rewinding


@pytest.mark.parametrize(
    ("law", "n_beads"),
    [("none", 100), ("lrm", 20), ("llm", 20), (te.ConstantBrake(10.0), 20), (te.ConstantBrake(300.0), 20)],
    ids=["none", "lrm", "llm", "constant10", "constant300-stick-slip"],
)
def test_reel_never_rewinds(law: str | te.ReelLaw, n_beads: int) -> None:
    if isinstance(law, str):
        result = deployment(law, n_beads)
    else:
        sim = te.Deployment(te.Scenario(n_beads=n_beads), law)
        sim.run_to_impact()
        result = sim.result()
    assert np.all(result.payout_rate_fps >= 0.0)  # exact: the friction solve clips at zero
    assert np.all(np.diff(result.payout_ft) >= 0.0)
    assert result.payout_ft[-1] == pytest.approx(result.scenario.tether.length_ft, rel=1e-12)


def brake_vector(
    const: float,
    command: float,
    len_gain: float,
    len_start: float,
    rate_gain: float,
    cap: float,
    decel: float,
    end: float,
) -> np.ndarray:
    b = laws.zero_coefficients()
    b[laws.B_CONST] = const
    b[laws.B_COMMAND] = command
    b[laws.B_LEN_GAIN] = len_gain
    b[laws.B_LEN_START] = len_start
    b[laws.B_RATE_GAIN] = rate_gain
    b[laws.B_RATE_CAP] = cap
    b[laws.B_RATE_DECEL] = decel
    b[laws.B_RATE_END] = end
    return b


# normal floats only: a subnormal tension (5e-324) underflows in tension / (m / dt), a rounding artefact
finite = functools.partial(st.floats, allow_subnormal=False)

brake_vectors = st.builds(
    brake_vector,
    const=finite(0.0, 100.0),
    command=finite(0.0, 100.0) | st.just(0.0),
    len_gain=finite(0.0, 10.0) | st.just(0.0),
    len_start=finite(0.0, 300.0),
    rate_gain=finite(0.0, 1e5) | st.just(0.0),
    cap=finite(0.0, 50.0) | st.just(math.inf),
    decel=finite(0.1, 500.0) | st.just(math.inf),
    end=finite(0.0, 20.0),
)


@settings(max_examples=300, deadline=None)
@given(
    b=brake_vectors,
    s=finite(0.0, 300.0),
    rate=finite(0.0, 150.0) | st.just(0.0),
    tension=finite(0.0, 1e4) | st.just(0.0),
    reel_mass=finite(0.05, 20.0),
    dt=finite(1e-6, 1e-2),
)
def test_implicit_reel_step_never_rewinds_and_solves_its_equation(
    b: np.ndarray, s: float, rate: float, tension: float, reel_mass: float, dt: float
) -> None:
    length = 300.0
    u, applied = dyn.solve_reel_rate(b, s, rate, tension, reel_mass, dt, length)
    assert u >= 0.0
    friction_at_u = dyn.brake_force(b, s, u, length)
    scale = tension + friction_at_u + reel_mass * (rate + u) / dt
    if u > 0.0:
        # backward Euler: m (u - rate) / dt = T - F_r(s, u); 1e-9 of the terms: rounding only
        assert reel_mass * (u - rate) / dt == pytest.approx(tension - friction_at_u, abs=1e-9 * scale)
        assert applied == pytest.approx(friction_at_u, abs=1e-9 * scale)
    else:
        # stopped: the friction needed to stop the reel within the step is within its limit F_r(s, 0)
        assert 0.0 <= applied <= dyn.brake_force(b, s, 0.0, length) + 1e-9 * scale
    if rate == 0.0 and tension <= dyn.brake_force(b, s, 0.0, length):
        assert u == 0.0  # a stopped reel stays stopped while the brake holds


# ---------------------------------------------------------------- 9. step convergence


@pytest.mark.slow
@pytest.mark.parametrize("law", ["none", "lrm", "llm_designed"])
def test_peak_load_converges_when_the_step_is_halved(law: str) -> None:
    if law == "llm_designed":
        from tether_env.reproduce import stored_llm_design

        law = stored_llm_design()  # type: ignore[assignment]
    full = deployment(law, 100, 1.0).metrics["max_tension_lbf"]
    half = deployment(law, 100, 0.5).metrics["max_tension_lbf"]
    # 2 %: the peak is a snatch transient resolved by the stable step (measured -5.3e-5 none, +3.6e-4 LRM,
    # +4.3e-3 designed LLM, whose peak is the brake force at full length)
    assert half == pytest.approx(full, rel=0.02)


def test_integrator_is_first_order_on_the_pendulum() -> None:
    h_stable = dyn.stable_step(short_line_scenario(drop_speed_fps=0.0, weight_per_length_lbf_ft=1e-4))
    final = []
    for h in (2e-5, 1e-5, 5e-6):  # record interval 5 ms = 250, 500, 1000 steps
        sim, _, _ = pendulum(5.0, 3.0, step_scale=h / h_stable)
        assert sim.dt == pytest.approx(h, rel=1e-12)
        final.append(sim.pos[-1].copy())
    e1 = float(np.linalg.norm(final[0] - final[1]))
    e2 = float(np.linalg.norm(final[1] - final[2]))
    order = math.log2(e1 / e2)
    # semi-implicit Euler is first order: 1 +- 0.05 (measured 1.0000)
    assert order == pytest.approx(1.0, abs=0.05)


# ---------------------------------------------------------- 10. bead-count convergence


@pytest.mark.slow
def test_peak_load_converges_with_bead_count() -> None:
    peaks = np.array([deployment("none", n).metrics["max_tension_lbf"] for n in (50, 100, 200)])
    # 5 %: the lumped line resolves the snatch wave; measured spread 0.41 % (2407, 2397, 2400 lbf)
    assert peaks.max() / peaks.min() - 1.0 < 0.05


# -------------------------------------------------------------------- 11. mirror symmetry


def test_mirrored_set_up_gives_mirrored_trajectory() -> None:
    scenario = short_line_scenario(environment=te.Environment())  # drag, standard atmosphere, gravity
    runs = []
    for sign in (1.0, -1.0):
        sim = te.Deployment(scenario)
        pos, _ = straight_state(sim, strain=-0.01, z0=-3000.0)  # slightly slack: taut/slack cycles
        xi = pos[:, 0] / pos[-1, 0]
        pos[:, 1] = sign * 10.0 * xi
        lateral = sign * (2.0 * np.cos(2.0 * np.pi * xi) + 20.0 * xi)
        vel = np.stack([100.0 + 3.0 * np.sin(np.pi * xi), lateral, 5.0 * xi**2], axis=1)
        sim.reset(pos, vel)
        sim.advance(2.0)
        runs.append((sim, sim.result()))
    (a, ra), (b, rb) = runs
    assert np.abs(a.pos[:, 1]).max() > 1.0  # there is lateral motion to mirror
    # 1e-9 m: the kernel's arithmetic is symmetric in y (measured: bitwise identical)
    np.testing.assert_allclose(b.pos * [1.0, -1.0, 1.0], a.pos, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(b.vel * [1.0, -1.0, 1.0], a.vel, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(rb.follower_position_ft * [1.0, -1.0, 1.0], ra.follower_position_ft, atol=1e-9)
    np.testing.assert_allclose(rb.element_tension_lbf, ra.element_tension_lbf, rtol=1e-12, atol=1e-9)


def test_a_flight_is_the_same_however_often_its_record_buffers_grow(monkeypatch) -> None:
    """Buffers that start with room for the whole flight give every record and metric of ones that grow from 3 rows."""
    simulate_module = importlib.import_module("tether_env.simulate")
    scenario = te.Scenario(n_beads=10)
    roomy = te.simulate("lrm", scenario)
    monkeypatch.setattr(simulate_module, "RECORD_SPAN_S", 0.01)  # 3 rows of 5 ms
    growths = []
    grow = simulate_module.Deployment._grow
    monkeypatch.setattr(simulate_module.Deployment, "_grow", lambda sim: growths.append(1) or grow(sim))
    grown = te.simulate("lrm", scenario)
    assert len(growths) > 10 and roomy.time_s.size > 8000
    assert roomy.metrics == grown.metrics
    for name, value in vars(roomy).items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(getattr(grown, name), value, err_msg=name)


# --------------------------------------------------------------------- 12. LRM halving


def lrm_plateau(result: te.DeploymentResult) -> tuple[float, np.ndarray]:
    """Median pay-out rate [ft/s] between 2 s after release and 0.5 s before snatch, and that window's rates."""
    window = (result.time_s > 2.0) & (result.time_s < result.snatch_time_s - 0.5)
    rates = result.payout_rate_fps[window]
    return float(np.median(rates)), rates


def test_lrm_clutch_does_not_chatter_and_is_step_independent() -> None:
    full = deployment("lrm", 20, 1.0)  # 20 beads: the coarsest, largest step (1 ms) is the hardest case
    half = deployment("lrm", 20, 0.5)
    plateau_full, rates = lrm_plateau(full)
    plateau_half, _ = lrm_plateau(half)
    assert plateau_full == pytest.approx(42.93, abs=0.05)  # R2 + sqrt(T / R1): just above R2 = 42.62 ft/s
    # 0.5 %: the implicit clutch has no step-size dependence beyond O(dt) (measured 5.9e-7 / 4.7e-6)
    assert plateau_half == pytest.approx(plateau_full, rel=5e-3)
    assert half.snatch_time_s == pytest.approx(full.snatch_time_s, rel=5e-3)
    # no chatter: on the plateau the rate moves by at most 1e-3 of itself per 5 ms record (an explicit
    # clutch jumps by the whole plateau); measured 2.6e-5 (1.1e-3 ft/s), and it stays in a 0.6 % band.
    assert np.abs(np.diff(rates)).max() < 1e-3 * plateau_full
    assert rates.max() - rates.min() < 0.01 * plateau_full
    assert rates.min() > 0.0
