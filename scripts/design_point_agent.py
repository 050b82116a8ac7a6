"""How far the trained agent's actions at the design point are from the LLM designed there.

``python scripts/design_point_agent.py [--policy models/ppo_base.zip] [--json PATH]`` flies the
design point (100 beads) with a ``"taper_spring"`` agent, records its actions, and replays
them open-loop with changes:

- as recorded (the agent's own J), and with the spring released or engaged throughout;
- with the spring engaged and ``a[0]`` raised by ``delta`` (clipped to 1);
- with a continuous spring gain, a fraction ``u`` of the LLM's (a hypothetical action mode:
  :class:`ScaledSpringEnv`), beside the agent's ``a[0]`` raised by ``delta``;

and flies the agent closed-loop with the bias of its action net moved by ``(d0, d1)``
(:data:`BIAS_SHIFTS`): the same network, its taper output raised by ``d0`` and its spring
output by ``d1`` in every state.

The replays say whether the LLM's J is a small change of the agent's actions away, and
whether one change alone (the spring, or the gain) improves on the agent: a policy-gradient
step sees only the one.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from agents.trained import load_trained
from tether_env.env import TetherReelEnv
from tether_env.params import Scenario

DELTAS = (0.1, 0.2, 0.5, 1.0)
"""Raises of ``a[0]`` over the agent's schedule."""
GAIN_FRACTIONS = (0.25, 0.5, 0.75, 0.9, 1.0, 1.1)
"""Spring gains, as fractions of the design-point LLM's."""
BIAS_SHIFTS = tuple((d0, d1) for d1 in (0.0, 0.2, 0.4) for d0 in (0.0, 0.04, 0.06, 0.08, 0.1))
"""Moves ``(d0, d1)`` of the action net's bias, flown closed-loop."""


class ScaledSpringEnv(TetherReelEnv):
    """The ``"taper_spring"`` env with the spring's gain ``gain_fraction`` times the passive law's, always engaged."""

    gain_fraction = 1.0

    def spring_gain_from_action(self, action: np.ndarray) -> float:  # noqa: D102
        return self.gain_fraction * super().spring_gain_from_action(np.array([0.0, 1.0]))


def replay(env: TetherReelEnv, action_at: Callable[[int], tuple[float, float]]) -> float:
    """J of one design-point episode whose k-th action is ``action_at(k)``."""
    env.reset(options={"scenario": Scenario()})
    k = 0
    while True:
        _, _, terminated, truncated, info = env.step(np.array(action_at(k), dtype=np.float32))
        k += 1
        if terminated or truncated:
            return float(info["metrics"]["objective_J"])


def closed_loop(env: TetherReelEnv, policy: Any) -> tuple[float, np.ndarray]:
    """J of the design point flown by ``policy``, and its actions (clipped)."""
    obs, _ = env.reset(options={"scenario": Scenario()})
    actions = []
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        actions.append(np.clip(np.ravel(action), -1.0, 1.0))
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return float(info["metrics"]["objective_J"]), np.array(actions)


def shifted_bias_J(env: TetherReelEnv, policy: Any, shift: tuple[float, float]) -> float:
    """Closed-loop J with the action net's bias moved by ``shift`` (restored afterwards)."""
    import torch

    bias = policy.model.policy.action_net.bias
    saved = bias.detach().clone()
    with torch.no_grad():
        bias.add_(torch.as_tensor(shift, dtype=bias.dtype))
    try:
        return closed_loop(env, policy)[0]
    finally:
        with torch.no_grad():
            bias.copy_(saved)


def main() -> None:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="models/ppo_base.zip", help="a trained model in the taper_spring mode")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    t0 = time.perf_counter()
    policy, env_kwargs = load_trained(args.policy)
    env_kwargs = {k: v for k, v in env_kwargs.items() if k != "design_point_fraction"}
    if env_kwargs.get("action") != "taper_spring":
        raise SystemExit(f"--policy must act in the taper_spring mode, not {env_kwargs.get('action')!r}")
    env = TetherReelEnv(**env_kwargs)
    closed_loop_j, recorded = closed_loop(env, policy)

    def a0(k: int, delta: float = 0.0) -> float:
        return float(min(recorded[min(k, len(recorded) - 1), 0] + delta, 1.0))

    out: dict = {
        "command": f"python scripts/design_point_agent.py --policy {args.policy}",
        "policy": args.policy,
        "env_kwargs": env_kwargs,
        "closed_loop_J": closed_loop_j,
        "actions": recorded.round(4).tolist(),
        "spring_engaged_steps": int((recorded[:, 1] > 0).sum()),
        "replayed_J": replay(env, lambda k: tuple(recorded[min(k, len(recorded) - 1)])),
        "spring_released_J": replay(env, lambda k: (a0(k), -1.0)),
        "spring_engaged_J": replay(env, lambda k: (a0(k), 1.0)),
        "spring_engaged_a0_raised_J": {str(d): replay(env, lambda k, d=d: (a0(k, d), 1.0)) for d in DELTAS},
    }
    scaled = ScaledSpringEnv(**env_kwargs)
    gains: dict[str, dict[str, float]] = {}
    for delta in (0.0, *DELTAS):
        gains[str(delta)] = {}
        for fraction in GAIN_FRACTIONS:
            scaled.gain_fraction = fraction
            gains[str(delta)][str(fraction)] = replay(scaled, lambda k, d=delta: (a0(k, d), 1.0))
    out["spring_gain_fraction_J"] = gains
    out["bias_shift_J"] = {f"{d0} {d1}": shifted_bias_J(env, policy, (d0, d1)) for d0, d1 in BIAS_SHIFTS}
    out["wall_time_s"] = round(time.perf_counter() - t0, 1)
    print(f"closed loop J = {closed_loop_j:.4f} (replayed {out['replayed_J']:.4f}); spring engaged at "
          f"{out['spring_engaged_steps']} of {len(recorded)} steps")
    print(f"spring released throughout: {out['spring_released_J']:.4f}; engaged: {out['spring_engaged_J']:.4f}")
    for d, j in out["spring_engaged_a0_raised_J"].items():
        print(f"spring engaged, a0 + {d}: {j:.4f}")
    for d, row in gains.items():
        print(f"a0 + {d}, spring gain " + "  ".join(f"{f}x: {j:.4f}" for f, j in row.items()))
    for shift, j in out["bias_shift_J"].items():
        print(f"closed loop, action bias moved by ({shift.replace(' ', ', ')}): {j:.4f}")
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
