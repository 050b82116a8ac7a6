"""The compiled bead-chain kernel: forces, bead release and the time step (Eqs. 1-10).

See :mod:`tether_env.physics` for the model and the integrator.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..aero import interp_cd
from ..atmosphere import lookup
from .layout import (
    P_ATM_DZ,
    P_ATM_Z0,
    P_BEAD_MASS,
    P_CONST_DENSITY,
    P_CONST_SOUND,
    P_DAMPER_CAP,
    P_DAMPING,
    P_DRAG_ON,
    P_DRAG_RATIO,
    P_DRAG_WIDTH,
    P_DT,
    P_EA,
    P_ELEMENT_LENGTH,
    P_FLAT_PLATE,
    P_FOLLOWER_AREA,
    P_FOLLOWER_MASS,
    P_GAUGE_ELEMENTS,
    P_GRAVITY,
    P_GROUND_Z,
    P_LEAD_AREA,
    P_LEAD_PRESCRIBED,
    P_LINE_DENSITY,
    P_LINE_LENGTH,
    P_MAX_SPEED,
    P_MAX_STRAIN,
    P_MIN_EXIT_LENGTH,
    P_REEL_MASS,
    P_SENSOR_GAIN,
    P_SKIN_FRICTION,
    R_ACCEL,
    R_ACCEL_MAX,
    R_ACCEL_MEAN,
    R_BRAKE_FORCE,
    R_FIRST,
    R_FOLLOWER_POS,
    R_FOLLOWER_VEL,
    R_LEAD_MASS,
    R_LEAD_POS,
    R_LEAD_VEL,
    R_MAX_TENSION,
    R_MAX_TENSION_ELEMENT,
    R_PAYOUT,
    R_RATE,
    R_REEL_TENSION,
    R_TIME,
    R_W_BRAKE,
    R_W_DAMP,
    R_W_DRAG,
    R_W_STOP,
    S_ACCEL,
    S_BRAKE_FORCE,
    S_FIRST,
    S_IMPACT,
    S_IMPACT_TIME,
    S_IMPACT_X,
    S_IMPACT_Y,
    S_INTERVAL_ACCEL_MAX,
    S_INTERVAL_ACCEL_SUM,
    S_INTERVAL_STEPS,
    S_INTERVAL_TENSION_ELEMENT,
    S_INTERVAL_TENSION_MAX,
    S_LEAD_MASS,
    S_LOCKED,
    S_MAX_ACCEL,
    S_MAX_ACCEL_TIME,
    S_MAX_RATE,
    S_MAX_TENSION,
    S_MAX_TENSION_ELEMENT,
    S_MAX_TENSION_TIME,
    S_PAYOUT,
    S_RATE,
    S_REEL_TENSION,
    S_RELEASES,
    S_SENSOR_X,
    S_SNATCH_TIME,
    S_STEPS,
    S_TIME,
    S_W_BRAKE,
    S_W_DAMP,
    S_W_DRAG,
    S_W_RECOIL,
    S_W_STOP,
    STATUS_DIVERGED,
    STATUS_FULL,
    STATUS_IMPACT,
    STATUS_LOCKED,
    STATUS_TIME,
)
from .reel import (
    solve_reel_rate,
)


@numba.njit(cache=True, inline="always")
def _line_drag(
    vx: float, vy: float, vz: float, rx: float, ry: float, rz: float, half_coef_sf: float, half_coef_fp: float
) -> tuple[float, float, float]:
    """Skin-friction and flat-plate drag on a node from one half element (Eqs. 8-10) [N].

    ``half_coef_*`` is ``rho A_w C / 4`` (a half element's area, and the 1/2 of the dynamic pressure).
    """
    v_par = vx * rx + vy * ry + vz * rz
    nx = vx - v_par * rx
    ny = vy - v_par * ry
    nz = vz - v_par * rz
    v_norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    f_par = -half_coef_sf * v_par * abs(v_par)
    return (
        f_par * rx - half_coef_fp * v_norm * nx,
        f_par * ry - half_coef_fp * v_norm * ny,
        f_par * rz - half_coef_fp * v_norm * nz,
    )


@numba.njit(cache=True, error_model="numpy")
def integrate(
    pos: np.ndarray,
    vel: np.ndarray,
    sc: np.ndarray,
    p: np.ndarray,
    brake: np.ndarray,
    cd_mach: np.ndarray,
    cd_lead: np.ndarray,
    atm_density: np.ndarray,
    atm_sound: np.ndarray,
    n_steps: int,
    record_every: int,
    rec: np.ndarray,
    rec_tension: np.ndarray,
    n_rec: int,
    stop_at_lock: bool,
) -> tuple[int, int]:
    """Advance the state by up to ``n_steps`` physics steps, in place.

    Parameters
    ----------
    pos, vel : (n + 1, 3) arrays
        Node positions [m] and velocities [m/s]; updated in place.
    sc : (N_SCALARS,) array
        Scalar state (``S_*`` indices); updated in place.
    p : (N_PARAMS,) array
        Parameters (``P_*`` indices).
    brake : (N_BRAKE,) array
        Brake coefficients (:mod:`tether_env.laws`).
    cd_mach, cd_lead : arrays
        The lead's drag table.
    atm_density, atm_sound : arrays
        Standard atmosphere tables on the grid ``P_ATM_Z0 + k P_ATM_DZ`` (altitude).
    n_steps : int
        Steps to take at most.
    record_every : int
        Write a record every this many steps (0: never).
    rec, rec_tension : arrays
        Record buffers, (rows, N_RECORD) and (rows, n); row ``n_rec`` is written next.
    n_rec : int
        Rows already written.
    stop_at_lock : bool
        Return (status ``STATUS_LOCKED``) right after the reel locks at full length.

    Returns
    -------
    status, n_rec
        Why the call returned (``STATUS_*``) and the rows written so far.
    """
    # the working state: one contiguous array per component, so that the bead loop vectorises
    n_nodes = pos.shape[0]
    px = np.empty(n_nodes)
    py = np.empty(n_nodes)
    pz = np.empty(n_nodes)
    vx = np.empty(n_nodes)
    vy = np.empty(n_nodes)
    vz = np.empty(n_nodes)
    for j in range(n_nodes):
        px[j] = pos[j, 0]
        py[j] = pos[j, 1]
        pz[j] = pos[j, 2]
        vx[j] = vel[j, 0]
        vy[j] = vel[j, 1]
        vz[j] = vel[j, 2]
    status, n_rec = _run(
        px, py, pz, vx, vy, vz, sc, p, brake, cd_mach, cd_lead, atm_density, atm_sound, n_steps, record_every,
        rec, rec_tension, n_rec, stop_at_lock,
    )
    for j in range(n_nodes):
        pos[j, 0] = px[j]
        pos[j, 1] = py[j]
        pos[j, 2] = pz[j]
        vel[j, 0] = vx[j]
        vel[j, 1] = vy[j]
        vel[j, 2] = vz[j]
    return status, n_rec


@numba.njit(cache=True, parallel=True)
def integrate_many(
    pos: numba.typed.List,
    vel: numba.typed.List,
    sc: numba.typed.List,
    p: numba.typed.List,
    brake: numba.typed.List,
    cd_mach: numba.typed.List,
    cd_lead: numba.typed.List,
    atm_density: np.ndarray,
    atm_sound: np.ndarray,
    n_steps: np.ndarray,
    record_every: np.ndarray,
    rec: numba.typed.List,
    rec_tension: numba.typed.List,
    n_rec: np.ndarray,
    stop_at_lock: np.ndarray,
    status: np.ndarray,
) -> None:
    """:func:`integrate` for many independent runs in one call, spread over the cores.

    Entry ``i`` of every list and array is run ``i``'s argument of :func:`integrate`; each
    run goes through the same compiled :func:`integrate`, so its results are those of a call
    of its own to the last bit. ``n_rec`` is updated in place and ``status`` receives each
    run's status. A list, not a stacked array: the runs' record buffers grow on their own.
    """
    for k in numba.prange(len(pos)):
        i = np.int64(k)  # prange counts unsigned; typed lists index signed
        status[i], n_rec[i] = integrate(
            pos[i], vel[i], sc[i], p[i], brake[i], cd_mach[i], cd_lead[i], atm_density, atm_sound,
            n_steps[i], record_every[i], rec[i], rec_tension[i], n_rec[i], stop_at_lock[i],
        )


@numba.njit(cache=True, error_model="numpy")
def _run(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    sc: np.ndarray,
    p: np.ndarray,
    brake: np.ndarray,
    cd_mach: np.ndarray,
    cd_lead: np.ndarray,
    atm_density: np.ndarray,
    atm_sound: np.ndarray,
    n_steps: int,
    record_every: int,
    rec: np.ndarray,
    rec_tension: np.ndarray,
    n_rec: int,
    stop_at_lock: bool,
) -> tuple[int, int]:
    """:func:`integrate` on the working state: node positions ``p*`` [m] and velocities ``v*`` [m/s]."""
    n = px.shape[0] - 1
    dt = p[P_DT]
    g = p[P_GRAVITY]
    ea = p[P_EA]
    l_el = p[P_ELEMENT_LENGTH]
    m_b = p[P_BEAD_MASS]
    c_full = p[P_DAMPING]
    mu = p[P_LINE_DENSITY]
    line_length = p[P_LINE_LENGTH]
    m_reel = p[P_REEL_MASS]
    width = p[P_DRAG_WIDTH]
    c_sf = p[P_SKIN_FRICTION]
    c_fp = p[P_FLAT_PLATE]
    m_f = p[P_FOLLOWER_MASS]
    drag_on = p[P_DRAG_ON] > 0.5
    prescribed = p[P_LEAD_PRESCRIBED] > 0.5
    const_rho = p[P_CONST_DENSITY]
    const_a = p[P_CONST_SOUND]
    atm_z0 = p[P_ATM_Z0]
    atm_dz = p[P_ATM_DZ]
    k_full = ea / l_el
    cap = p[P_DAMPER_CAP]
    sensor_gain = p[P_SENSOR_GAIN]
    q_full = 0.25 * width * l_el  # a full element's q (see the exiting element's drag)
    step_bead = dt / m_b
    dt_g = dt * g

    gauge = int(p[P_GAUGE_ELEMENTS])
    cumulative = np.zeros(n + 1)
    tension = np.zeros(n)  # element 0: the exiting element; element i >= first: interior
    p_damp_el = np.zeros(n)  # damper power of each interior element [W]
    p_drag_el = np.zeros(n)  # power of the line drag on each interior element, negated [W]

    status = STATUS_TIME
    for _step in range(n_steps):
        if record_every > 0 and n_rec >= rec.shape[0]:
            return STATUS_FULL, n_rec  # checked before the step, so no record is lost
        first = int(sc[S_FIRST])
        s = sc[S_PAYOUT]
        rate = sc[S_RATE]
        locked = sc[S_LOCKED] > 0.5
        t = sc[S_TIME]

        # -- air density: the table at the lead, linearised along the line
        rho0 = 0.0
        drho = 0.0  # d rho / d h
        z0 = pz[0]
        if drag_on:
            if const_rho >= 0.0:
                rho0 = const_rho
            else:
                rho0 = lookup(-z0, atm_z0, atm_dz, atm_density)
                drho = (lookup(-z0 + atm_dz, atm_z0, atm_dz, atm_density) - rho0) / atm_dz

        # -- the exiting element, lead -> node first (Eqs. 4-5, 7-10) ------------------------
        l_u = s - (n - first) * l_el
        l_stiff = max(l_u, p[P_MIN_EXIT_LENGTH])
        k_e = ea / l_stiff
        c_e = c_full * l_el / l_stiff
        reel_rate = 0.0 if locked else rate
        dx = px[first] - px[0]
        dy = py[first] - py[0]
        dz = pz[first] - pz[0]
        dl = math.sqrt(dx * dx + dy * dy + dz * dz)
        if dl > 1e-12:
            rx = dx / dl
            ry = dy / dl
            rz = dz / dl
        else:
            rx = 0.0
            ry = 0.0
            rz = 0.0
        dvx = vx[first] - vx[0]
        dvy = vy[first] - vy[0]
        dvz = vz[first] - vz[0]
        stretch_rate = dvx * rx + dvy * ry + dvz * rz - reel_rate
        t_exit = 0.0
        p_damp = 0.0
        if dl >= l_u and dl > 1e-12:
            spring = k_e * (dl - l_u)
            damp = c_e * stretch_rate
            limit = cap * spring  # the damper carries at most cap times the spring force
            damp = limit if damp > limit else damp
            t_exit = spring + damp
            if t_exit < 0.0:
                t_exit = 0.0
                damp = -spring
            p_damp += damp * stretch_rate
        tension[0] = t_exit
        step_max_t = 0.0
        step_max_e = 0
        if t_exit > step_max_t:
            step_max_t = t_exit
        fx = t_exit * rx
        fy = t_exit * ry
        fz = t_exit * rz
        f0x = 0.0 + fx  # force on the lead, summed from zero in the original order
        f0y = 0.0 + fy
        f0z = 0.0 + fz
        fbx = 0.0 - fx  # the exiting element's force on node first
        fby = 0.0 - fy
        fbz = 0.0 - fz
        p_drag = 0.0
        if drag_on and l_u > 0.0:
            q = 0.25 * width * l_u  # 1/2 rho A_w / 2 per unit density: half the element to each node
            qa = q * rho0
            fxa, fya, fza = _line_drag(vx[0], vy[0], vz[0], rx, ry, rz, qa * c_sf, qa * c_fp)
            qb = q * (rho0 - drho * (pz[first] - z0))
            fxb, fyb, fzb = _line_drag(vx[first], vy[first], vz[first], rx, ry, rz, qb * c_sf, qb * c_fp)
            f0x += fxa
            f0y += fya
            f0z += fza
            fbx += fxb
            fby += fyb
            fbz += fzb
            p_drag -= (
                fxa * vx[0] + fya * vy[0] + fza * vz[0]
                + fxb * vx[first] + fyb * vy[first] + fzb * vz[first]
            )

        # -- the released beads: interior elements and semi-implicit Euler, one vector pass --
        if drag_on:  # drag as a constant: each variant of the pass is compiled without the test
            fnx, fny, fnz = _beads(
                px, py, pz, vx, vy, vz, tension, p_damp_el, p_drag_el, first, n, fbx, fby, fbz,
                l_el, k_full, c_full, cap, True, q_full, c_sf, c_fp, rho0, drho, z0, step_bead, dt, dt_g,
            )
        else:
            fnx, fny, fnz = _beads(
                px, py, pz, vx, vy, vz, tension, p_damp_el, p_drag_el, first, n, fbx, fby, fbz,
                l_el, k_full, c_full, cap, False, q_full, c_sf, c_fp, rho0, drho, z0, step_bead, dt, dt_g,
            )
        for e in range(first, n):  # in element order: the sums of the element-by-element loop
            p_damp += p_damp_el[e]
            p_drag -= p_drag_el[e]
            if tension[e] > step_max_t:
                step_max_t = tension[e]
                step_max_e = e
        for e in range(1, first):
            tension[e] = 0.0
        if gauge > 1:  # the line load: the mean tension over a gauge of `gauge` elements
            step_max_t, step_max_e = _gauge_max(tension, cumulative, first, n, gauge)

        # -- projectile drag (Eq. 6) --------------------------------------------------------
        if drag_on:
            for node in (0, n):
                ux = vx[node]
                uy = vy[node]
                uz = vz[node]
                speed = math.sqrt(ux * ux + uy * uy + uz * uz)
                if const_a > 0.0:
                    sound = const_a
                else:
                    sound = lookup(-pz[node], atm_z0, atm_dz, atm_sound)
                cd = interp_cd(speed / sound, cd_mach, cd_lead)
                if node == 0:
                    area = p[P_LEAD_AREA]
                    rho_node = rho0
                else:
                    area = p[P_FOLLOWER_AREA]
                    cd *= p[P_DRAG_RATIO]
                    rho_node = rho0 - drho * (pz[n] - z0)
                coef = 0.5 * rho_node * area * cd * speed
                if node == 0:
                    f0x -= coef * ux
                    f0y -= coef * uy
                    f0z -= coef * uz
                else:
                    fnx -= coef * ux
                    fny -= coef * uy
                    fnz -= coef * uz
                p_drag += coef * speed * speed

        # -- recoil of the paid-out line on the lead: its momentum flux mu s_dot^2 ---------
        if not locked and not prescribed:
            thrust = mu * rate * rate
            f0x -= thrust * rx  # along the exiting element
            f0y -= thrust * ry
            f0z -= thrust * rz
            sc[S_W_RECOIL] -= thrust * (rx * vx[0] + ry * vy[0] + rz * vz[0]) * dt

        # -- follower specific force: what an accelerometer on it reads --------------------
        m_follower = m_f
        if sensor_gain < 1.0:  # read through a first-order low-pass filter, settled at the first step
            if sc[S_STEPS] == 0.0:
                sc[S_SENSOR_X] = fnx / m_follower
                sc[S_SENSOR_X + 1] = fny / m_follower
                sc[S_SENSOR_X + 2] = fnz / m_follower
            ax = sc[S_SENSOR_X] + sensor_gain * (fnx / m_follower - sc[S_SENSOR_X])
            ay = sc[S_SENSOR_X + 1] + sensor_gain * (fny / m_follower - sc[S_SENSOR_X + 1])
            az = sc[S_SENSOR_X + 2] + sensor_gain * (fnz / m_follower - sc[S_SENSOR_X + 2])
            sc[S_SENSOR_X] = ax
            sc[S_SENSOR_X + 1] = ay
            sc[S_SENSOR_X + 2] = az
            accel = math.sqrt(ax * ax + ay * ay + az * az)
        else:
            accel = math.sqrt(fnx**2 + fny**2 + fnz**2) / m_follower

        # -- reel (Eqs. 11-12) with the brake solved implicitly -----------------------------
        new_rate = 0.0
        applied = 0.0
        if not locked:
            m_eff = 0.5 * (m_reel + mu * (line_length - s))
            new_rate, applied = solve_reel_rate(brake, s, rate, t_exit, m_eff, dt, line_length)

        # -- lead and follower: semi-implicit Euler -----------------------------------------
        if prescribed:
            px[0] += dt * vx[0]
            py[0] += dt * vy[0]
            pz[0] += dt * vz[0]
        else:
            _kick_drift(px, py, pz, vx, vy, vz, 0, dt / sc[S_LEAD_MASS], f0x, f0y, f0z, dt, dt_g)
        _kick_drift(px, py, pz, vx, vy, vz, n, dt / m_follower, fnx, fny, fnz, dt, dt_g)

        # -- pay-out, full-length stop and bead release -------------------------------------
        if not locked:
            s_new = s + dt * new_rate
            sc[S_W_BRAKE] += applied * new_rate * dt
            if s_new >= line_length:
                m_eff = 0.5 * (m_reel + mu * (line_length - s))
                sc[S_W_STOP] += 0.5 * m_eff * new_rate * new_rate
                s_new = line_length
                new_rate = 0.0
                sc[S_LOCKED] = 1.0
                sc[S_SNATCH_TIME] = t + dt
            sc[S_PAYOUT] = s_new
            sc[S_RATE] = new_rate
            if new_rate > sc[S_MAX_RATE]:
                sc[S_MAX_RATE] = new_rate
            while first > 1 and s_new - (n - first) * l_el >= 1.5 * l_el:
                _release_bead(px, py, pz, vx, vy, vz, sc, first, n, l_el, m_b, s_new - (n - first) * l_el, new_rate)
                first -= 1
        sc[S_BRAKE_FORCE] = applied
        sc[S_REEL_TENSION] = t_exit
        sc[S_ACCEL] = accel

        # -- bookkeeping -----------------------------------------------------------------
        sc[S_W_DAMP] += p_damp * dt
        sc[S_W_DRAG] += p_drag * dt
        sc[S_TIME] = t + dt
        sc[S_STEPS] += 1.0
        if step_max_t > sc[S_MAX_TENSION]:
            sc[S_MAX_TENSION] = step_max_t
            sc[S_MAX_TENSION_ELEMENT] = step_max_e
            sc[S_MAX_TENSION_TIME] = t
        if accel > sc[S_MAX_ACCEL]:
            sc[S_MAX_ACCEL] = accel
            sc[S_MAX_ACCEL_TIME] = t
        sc[S_INTERVAL_ACCEL_SUM] += accel
        if accel > sc[S_INTERVAL_ACCEL_MAX]:
            sc[S_INTERVAL_ACCEL_MAX] = accel
        if step_max_t > sc[S_INTERVAL_TENSION_MAX]:
            sc[S_INTERVAL_TENSION_MAX] = step_max_t
            sc[S_INTERVAL_TENSION_ELEMENT] = step_max_e
        sc[S_INTERVAL_STEPS] += 1.0

        # -- ground impact ---------------------------------------------------------------
        ground = p[P_GROUND_Z]
        if pz[0] >= ground:
            z_prev = pz[0] - dt * vz[0]
            frac = (ground - z_prev) / (pz[0] - z_prev) if pz[0] > z_prev else 1.0
            sc[S_IMPACT] = 1.0
            sc[S_IMPACT_TIME] = t + frac * dt
            sc[S_IMPACT_X] = px[0] - (1.0 - frac) * dt * vx[0]
            sc[S_IMPACT_Y] = py[0] - (1.0 - frac) * dt * vy[0]
            status = STATUS_IMPACT

        write = record_every > 0 and (sc[S_INTERVAL_STEPS] >= record_every or status != STATUS_TIME)
        if write or (stop_at_lock and sc[S_LOCKED] > 0.5 and not locked):
            if not _state_ok(px, py, pz, vx, vy, vz, sc, p, tension, k_full):
                status = STATUS_DIVERGED
        if write and status != STATUS_DIVERGED:
            _write_record(rec, rec_tension, n_rec, px, py, pz, vx, vy, vz, sc, tension, n)
            n_rec += 1
        if status != STATUS_TIME:
            return status, n_rec
        if stop_at_lock and sc[S_LOCKED] > 0.5 and not locked:
            return STATUS_LOCKED, n_rec
    if not _state_ok(px, py, pz, vx, vy, vz, sc, p, tension, k_full):
        return STATUS_DIVERGED, n_rec
    return status, n_rec


@numba.njit(cache=True, error_model="numpy")
def _gauge_max(tension: np.ndarray, cumulative: np.ndarray, first: int, n: int, gauge: int) -> tuple[float, int]:
    """Largest mean tension over ``gauge`` consecutive released elements [N], and the last element of that gauge.

    The released elements in line order are the exiting element 0 and ``first .. n - 1``.
    """
    n_rel = n - first + 1
    w = min(gauge, n_rel)
    cumulative[0] = 0.0
    cumulative[1] = tension[0]
    for k in range(2, n_rel + 1):
        cumulative[k] = cumulative[k - 1] + tension[first + k - 2]
    best = -1.0
    best_k = w
    for k in range(w, n_rel + 1):
        window = cumulative[k] - cumulative[k - w]
        if window > best:
            best = window
            best_k = k
    return best / w, (0 if best_k == 1 else first + best_k - 2)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _element(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    j: int,
    fbx: float,
    fby: float,
    fbz: float,
    l_el: float,
    k_full: float,
    c_full: float,
    cap: float,
    drag: bool,
    q: float,
    c_sf: float,
    c_fp: float,
    rho0: float,
    drho: float,
    z0: float,
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """Interior element ``j`` (bead ``j`` to bead ``j + 1``, full length): tension (Eq. 4) and line drag.

    Branch-free (``drag`` is a constant in each caller), so that a loop over the elements
    vectorises. ``fb*`` is the force of element ``j - 1`` on bead ``j`` [N]; the sums are
    taken in the order of the element-by-element accumulation, so the results are the same
    to the last bit.

    Returns
    -------
    gx, gy, gz, fnx, fny, fnz, tension, p_damp, p_drag
        The total force on bead ``j`` [N], the force of element ``j`` on bead ``j + 1`` [N],
        the tension [N], the damper power [W] and the negated power of the line drag [W].
    """
    ua = vx[j]
    va = vy[j]
    wa = vz[j]
    ub = vx[j + 1]
    vb = vy[j + 1]
    wb = vz[j + 1]
    dx = px[j + 1] - px[j]
    dy = py[j + 1] - py[j]
    dz = pz[j + 1] - pz[j]
    dl = math.sqrt(dx * dx + dy * dy + dz * dz)
    ok = dl > 1e-12
    rx = dx / dl if ok else 0.0
    ry = dy / dl if ok else 0.0
    rz = dz / dl if ok else 0.0
    stretch_rate = (ub - ua) * rx + (vb - va) * ry + (wb - wa) * rz
    spring = k_full * (dl - l_el)
    damp = c_full * stretch_rate
    limit = cap * max(spring, 0.0)  # NaN (no limit) for an infinite cap on a slack element
    damp = limit if damp > limit else damp  # the damper pulls at most cap times the spring force
    ten = spring + damp
    slack = ten < 0.0  # a line cannot push: the damper carries at most the spring force
    damp = -spring if slack else damp
    ten = 0.0 if slack else ten
    taut = (dl >= l_el) & ok
    ten = ten if taut else 0.0
    p_damp = damp * stretch_rate if taut else 0.0
    fx = ten * rx
    fy = ten * ry
    fz = ten * rz
    fnx = 0.0 - fx
    fny = 0.0 - fy
    fnz = 0.0 - fz
    if drag:
        qa = q * (rho0 - drho * (pz[j] - z0))
        fxa, fya, fza = _line_drag(ua, va, wa, rx, ry, rz, qa * c_sf, qa * c_fp)
        qb = q * (rho0 - drho * (pz[j + 1] - z0))
        fxb, fyb, fzb = _line_drag(ub, vb, wb, rx, ry, rz, qb * c_sf, qb * c_fp)
        fnx += fxb
        fny += fyb
        fnz += fzb
        p_drag = fxa * ua + fya * va + fza * wa + fxb * ub + fyb * vb + fzb * wb
        gx = fbx + fx + fxa
        gy = fby + fy + fya
        gz = fbz + fz + fza
    else:
        p_drag = 0.0
        gx = fbx + fx
        gy = fby + fy
        gz = fbz + fz
    return gx, gy, gz, fnx, fny, fnz, ten, p_damp, p_drag


@numba.njit(cache=True, inline="always", error_model="numpy")
def _beads(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    tension: np.ndarray,
    p_damp_el: np.ndarray,
    p_drag_el: np.ndarray,
    first: int,
    n: int,
    fbx: float,
    fby: float,
    fbz: float,
    l_el: float,
    k_full: float,
    c_full: float,
    cap: float,
    drag: bool,
    q: float,
    c_sf: float,
    c_fp: float,
    rho0: float,
    drho: float,
    z0: float,
    step_bead: float,
    dt: float,
    dt_g: float,
) -> tuple[float, float, float]:
    """Interior elements ``first .. n - 1`` and the semi-implicit Euler step of beads ``first .. n - 1``.

    One pass over the beads: bead ``j`` is stepped as soon as elements ``j - 1`` and ``j``
    have their forces, and no later element reads it. ``fb*`` is the force of the exiting
    element on bead ``first`` [N]. Writes each element's tension, damper power and negated
    drag power; returns the force of the last element on the follower [N], taken before
    the pass moves bead ``n - 1``.
    """
    fn_last = (fbx, fby, fbz)
    if first < n:
        _, _, _, fnx, fny, fnz, _, _, _ = _element(
            px, py, pz, vx, vy, vz, n - 1, 0.0, 0.0, 0.0, l_el, k_full, c_full, cap, drag, q, c_sf, c_fp, rho0, drho, z0
        )
        fn_last = (fnx, fny, fnz)
    # views from bead first: their indices count up from 0, which keeps the loop's indexing affine
    xs = px[first:]
    ys = py[first:]
    zs = pz[first:]
    us = vx[first:]
    vs = vy[first:]
    ws = vz[first:]
    ts = tension[first:]
    p_damp_s = p_damp_el[first:]
    p_drag_s = p_drag_el[first:]
    for k in range(n - first):
        gx, gy, gz, fbx, fby, fbz, ten, p_damp, p_drag = _element(
            xs, ys, zs, us, vs, ws, k, fbx, fby, fbz, l_el, k_full, c_full, cap, drag, q, c_sf, c_fp, rho0, drho, z0
        )
        ts[k] = ten
        p_damp_s[k] = p_damp
        p_drag_s[k] = p_drag
        ua = us[k] + step_bead * gx
        va = vs[k] + step_bead * gy
        wa = ws[k] + (step_bead * gz + dt_g)
        us[k] = ua
        vs[k] = va
        ws[k] = wa
        xs[k] += dt * ua
        ys[k] += dt * va
        zs[k] += dt * wa
    return fn_last


@numba.njit(cache=True, inline="always")
def _kick_drift(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    j: int,
    dt_over_m: float,
    fx: float,
    fy: float,
    fz: float,
    dt: float,
    dt_g: float,
) -> None:
    """Semi-implicit Euler for node j under force ``f`` [N]: v += dt (F / m + g z), then x += dt v."""
    vx[j] += dt_over_m * fx
    vy[j] += dt_over_m * fy
    vz[j] += dt_over_m * fz + dt_g
    px[j] += dt * vx[j]
    py[j] += dt * vy[j]
    pz[j] += dt * vz[j]


@numba.njit(cache=True)
def _release_bead(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    sc: np.ndarray,
    first: int,
    n: int,
    l_el: float,
    m_b: float,
    l_exit: float,
    rate: float,
) -> None:
    """Release node ``first - 1`` onto the exiting element's chord, strain and strain rate unchanged.

    The bead takes the velocity of the line material there, which has left the reel at
    ``s_dot``. The momentum it carries beyond the lead's was given to the line by the
    reel: the lead feels it as the continuous recoil ``mu s_dot^2`` (see :func:`integrate`).
    """
    j = first - 1
    frac = l_el / l_exit  # arc l from node first, along an element of unstretched length l_exit
    dx = px[0] - px[first]
    dy = py[0] - py[first]
    dz = pz[0] - pz[first]
    dl = math.sqrt(dx * dx + dy * dy + dz * dz)
    # unit vector from the lead towards the line: the line material leaves the reel along it
    if dl > 1e-12:
        ox = -dx / dl
        oy = -dy / dl
        oz = -dz / dl
    else:
        ox = 0.0
        oy = 0.0
        oz = 0.0
    exit_v = (vx[0] + rate * ox, vy[0] + rate * oy, vz[0] + rate * oz)
    px[j] = px[first] + frac * dx
    py[j] = py[first] + frac * dy
    pz[j] = pz[first] + frac * dz
    vx[j] = vx[first] + frac * (exit_v[0] - vx[first])
    vy[j] = vy[first] + frac * (exit_v[1] - vy[first])
    vz[j] = vz[first] + frac * (exit_v[2] - vz[first])
    sc[S_FIRST] = j
    sc[S_LEAD_MASS] -= m_b
    sc[S_RELEASES] += 1.0


@numba.njit(cache=True)
def _state_ok(
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    sc: np.ndarray,
    p: np.ndarray,
    tension: np.ndarray,
    k_full: float,
) -> bool:
    """False if the state is non-finite or clearly non-physical (a diverging run)."""
    first = int(sc[S_FIRST])
    vmax2 = p[P_MAX_SPEED] ** 2
    n_nodes = px.shape[0]
    for j in range(n_nodes):
        if j > 0 and j < first:
            continue
        for c in (px[j], py[j], pz[j], vx[j], vy[j], vz[j]):
            if not math.isfinite(c):
                return False
        if vx[j] ** 2 + vy[j] ** 2 + vz[j] ** 2 > vmax2:
            return False
    t_max = p[P_MAX_STRAIN] * p[P_EA]
    for e in range(n_nodes - 1):
        if not math.isfinite(tension[e]) or tension[e] > t_max:
            return False
    return math.isfinite(sc[S_PAYOUT]) and math.isfinite(sc[S_RATE])


@numba.njit(cache=True)
def _write_record(
    rec: np.ndarray,
    rec_tension: np.ndarray,
    row: int,
    px: np.ndarray,
    py: np.ndarray,
    pz: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    vz: np.ndarray,
    sc: np.ndarray,
    tension: np.ndarray,
    n: int,
) -> None:
    """Write record ``row`` and start a new record interval."""
    r = rec[row]
    r[R_TIME] = sc[S_TIME]
    for d, (x, v) in enumerate(((px, vx), (py, vy), (pz, vz))):
        r[R_LEAD_POS + d] = x[0]
        r[R_LEAD_VEL + d] = v[0]
        r[R_FOLLOWER_POS + d] = x[n]
        r[R_FOLLOWER_VEL + d] = v[n]
    r[R_PAYOUT] = sc[S_PAYOUT]
    r[R_RATE] = sc[S_RATE]
    r[R_BRAKE_FORCE] = sc[S_BRAKE_FORCE]
    r[R_REEL_TENSION] = sc[S_REEL_TENSION]
    r[R_MAX_TENSION] = sc[S_INTERVAL_TENSION_MAX]
    r[R_MAX_TENSION_ELEMENT] = sc[S_INTERVAL_TENSION_ELEMENT]
    r[R_ACCEL_MEAN] = sc[S_INTERVAL_ACCEL_SUM] / max(sc[S_INTERVAL_STEPS], 1.0)
    r[R_ACCEL_MAX] = sc[S_INTERVAL_ACCEL_MAX]
    r[R_W_DRAG] = sc[S_W_DRAG]
    r[R_W_DAMP] = sc[S_W_DAMP]
    r[R_W_BRAKE] = sc[S_W_BRAKE]
    r[R_W_STOP] = sc[S_W_STOP]
    r[R_FIRST] = sc[S_FIRST]
    r[R_LEAD_MASS] = sc[S_LEAD_MASS]
    r[R_ACCEL] = sc[S_ACCEL]
    for e in range(n):
        rec_tension[row, e] = tension[e]
    sc[S_INTERVAL_STEPS] = 0.0
    sc[S_INTERVAL_ACCEL_SUM] = 0.0
    sc[S_INTERVAL_ACCEL_MAX] = 0.0
    sc[S_INTERVAL_TENSION_MAX] = 0.0
    sc[S_INTERVAL_TENSION_ELEMENT] = 0.0
