"""The physics: the compiled bead-chain model of lead, follower, tether and reel (Eqs. 1-14), in SI.

Layout
------
Nodes ``0 .. n`` with ``n = n_beads + 1``: node 0 is the lead, node ``n`` the follower,
nodes ``1 .. n-1`` the tether beads. Element ``i`` joins nodes ``i`` and ``i + 1``. The
frame is a flat Earth, ``x`` downrange, ``y`` lateral, ``z`` down, origin on the ground
below the release point (altitude ``h = -z``).

Beads leave the reel from the follower's end: node ``n - 1`` first, node 1 last.
``first`` is the innermost released node; the *exiting element* joins the lead (the reel
exit) to node ``first``, and its unstretched length is ``l_exit = s - (n - first) l``
with ``s`` the line paid out and ``l = L / n`` the element length. Released node ``j``
sits at arc length ``(n - j) l`` from the follower along the line.

Mass lumping: bead ``j`` carries ``m_b = mu l``; the follower carries the half element at
its end (``mu l / 2``); the lead carries the reel, the line still on it and the line of the
exiting element. Bead ``j`` is released once all the line it represents, arc
``(n - j +- 1/2) l``, has left the reel: when ``l_exit`` reaches ``3 l / 2`` (the paper's
rule: "the unreeled line mass exceeds the released bead mass by one bead", counting the
follower's half element). It is placed on the exiting element's chord at arc ``l`` from
node ``first`` with the velocity of the line material there, interpolated between node
``first`` and the material leaving the reel (lead velocity plus ``s_dot`` along the line).
Strain and strain rate are then the same on both new elements as on the old one, so the
line force does not jump. The exiting element is therefore never shorter than ``l / 2``
after the first release; before it (``s < l / 2`` just after separation) its stiffness
length is floored at ``l / 2``, a line compliance error below ``T l / (2 EA)`` (1 mm at
40 lbf), so the stable step is set by full-length elements throughout.

Element tension (Eq. 4), Kelvin-Voigt with ``k_i = EA / l_i`` and ``c_i = c_full l / l_i``::

    T_i = max(0, k_i (dl_i - l_i) + min(c_i d(dl_i - l_i)/dt, cap k_i (dl_i - l_i)))  if dl_i >= l_i, else 0

``c_full`` and ``cap`` come from the line model (:class:`tether_env.params.LineModel`);
the per-element model has no cap. The load the metrics read is the largest mean tension
over ``P_GAUGE_ELEMENTS`` consecutive released elements (one for the per-element model).
The follower's accelerometer reads its specific force raw, or through a first-order
low-pass filter (gain ``P_SENSOR_GAIN`` per step, state ``S_SENSOR_X .. + 2``).

Reel (Eqs. 11-12): ``I_r / r^2 = (m_reel + mu (L - s)) / 2`` (the loaded reel), so
``s_ddot = 2 (T_0 - F_r) / (m_reel + mu (L - s))``, the radius cancelling.

Integrator
----------
Semi-implicit (symplectic) Euler, first order: forces from ``(x_k, v_k)``, then
``v_{k+1} = v_k + dt a_k`` and ``x_{k+1} = x_k + dt v_{k+1}``. The reel speed is solved
implicitly in the brake (backward Euler in ``s_dot``, closed form for the quadratic rate
law), which keeps the very stiff LRM from chattering; friction is set-valued, so the
solve returns ``s_dot = 0`` whenever the line tension cannot overcome the brake. The
reel locks at full length (``s = L``, ``s_dot = 0``); the reel's kinetic energy lost there
is booked in ``W_STOP``.

Modules: :mod:`.layout` (the kernel's array layouts), :mod:`.reel` (Eqs. 11-14),
:mod:`.kernel` (Eqs. 1-10, bead release, the step loop) and :mod:`.setup` (packing
parameters, the stable step, initial states).

Inside :func:`integrate` the node states are held as one contiguous array per component,
and the interior elements and released beads are handled in one branch-free pass that
the compiler vectorises (:func:`_beads`); the exiting element, the projectiles and the
reel stay scalar. Every force and power is summed in the order of the plain
element-by-element loop, so the results are the same to the last bit.
"""

from __future__ import annotations

from .kernel import (
    integrate,
    integrate_many,
)
from .layout import (
    N_PARAMS,
    N_RECORD,
    N_SCALARS,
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
    brake_force,
    solve_reel_rate,
)
from .setup import (
    ATMOSPHERE,
    MIN_EXIT_LENGTH_FRACTION,
    STABILITY_SAFETY,
    deployed_state,
    node_masses,
    pack,
    physics_step,
    release_state,
    stable_step,
)

__all__ = [
    "ATMOSPHERE",
    "MIN_EXIT_LENGTH_FRACTION",
    "N_PARAMS",
    "N_RECORD",
    "N_SCALARS",
    "P_ATM_DZ",
    "P_ATM_Z0",
    "P_BEAD_MASS",
    "P_CONST_DENSITY",
    "P_CONST_SOUND",
    "P_DAMPER_CAP",
    "P_DAMPING",
    "P_DRAG_ON",
    "P_DRAG_RATIO",
    "P_DRAG_WIDTH",
    "P_DT",
    "P_EA",
    "P_ELEMENT_LENGTH",
    "P_FLAT_PLATE",
    "P_FOLLOWER_AREA",
    "P_FOLLOWER_MASS",
    "P_GAUGE_ELEMENTS",
    "P_GRAVITY",
    "P_GROUND_Z",
    "P_LEAD_AREA",
    "P_LEAD_PRESCRIBED",
    "P_LINE_DENSITY",
    "P_LINE_LENGTH",
    "P_MAX_SPEED",
    "P_MAX_STRAIN",
    "P_MIN_EXIT_LENGTH",
    "P_REEL_MASS",
    "P_SENSOR_GAIN",
    "P_SKIN_FRICTION",
    "R_ACCEL",
    "R_ACCEL_MAX",
    "R_ACCEL_MEAN",
    "R_BRAKE_FORCE",
    "R_FIRST",
    "R_FOLLOWER_POS",
    "R_FOLLOWER_VEL",
    "R_LEAD_MASS",
    "R_LEAD_POS",
    "R_LEAD_VEL",
    "R_MAX_TENSION",
    "R_MAX_TENSION_ELEMENT",
    "R_PAYOUT",
    "R_RATE",
    "R_REEL_TENSION",
    "R_TIME",
    "R_W_BRAKE",
    "R_W_DAMP",
    "R_W_DRAG",
    "R_W_STOP",
    "STABILITY_SAFETY",
    "STATUS_DIVERGED",
    "STATUS_FULL",
    "STATUS_IMPACT",
    "STATUS_LOCKED",
    "STATUS_TIME",
    "S_ACCEL",
    "S_BRAKE_FORCE",
    "S_FIRST",
    "S_IMPACT",
    "S_IMPACT_TIME",
    "S_IMPACT_X",
    "S_IMPACT_Y",
    "S_INTERVAL_ACCEL_MAX",
    "S_INTERVAL_ACCEL_SUM",
    "S_INTERVAL_STEPS",
    "S_INTERVAL_TENSION_ELEMENT",
    "S_INTERVAL_TENSION_MAX",
    "S_LEAD_MASS",
    "S_LOCKED",
    "S_MAX_ACCEL",
    "S_MAX_ACCEL_TIME",
    "S_MAX_RATE",
    "S_MAX_TENSION",
    "S_MAX_TENSION_ELEMENT",
    "S_MAX_TENSION_TIME",
    "S_PAYOUT",
    "S_RATE",
    "S_REEL_TENSION",
    "S_RELEASES",
    "S_SENSOR_X",
    "S_SNATCH_TIME",
    "S_STEPS",
    "S_TIME",
    "S_W_BRAKE",
    "S_W_DAMP",
    "S_W_DRAG",
    "S_W_RECOIL",
    "S_W_STOP",
    "brake_force",
    "deployed_state",
    "integrate",
    "integrate_many",
    "node_masses",
    "pack",
    "physics_step",
    "release_state",
    "solve_reel_rate",
    "stable_step",
]
