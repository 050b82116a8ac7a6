"""tether-env: a tether-deployment model of two projectiles and a reel, as a Gymnasium environment.

The physics reproduces the bead-chain model of "Improved Deployment Characteristics of a
Tether-Connected Munition System" (lead and follower projectiles joined by a tether that
unreels from a braked reel on the lead). :func:`simulate` runs one deployment with a reel
law; :func:`design` finds a law's parameters by Nelder-Mead on the objective J. Importing
the package registers the Gymnasium environments ``TetherReel-v1``, ``TetherReelRandom-v1``
and their variants (:mod:`tether_env.registration`); :mod:`tether_env.interfaces` holds the
brake interfaces through which an action reaches the reel.
"""

from __future__ import annotations

from .design import DesignResult, design, load_design, load_schedule
from .interfaces import BrakeForce, BrakeInterface, LawScale, RateSetpoint
from .laws import LLM, LRM, ConstantBrake, NoBrake, ReelLaw, TaperedRateLimit, make_law
from .params import (
    Environment,
    FollowerParams,
    LeadParams,
    LineModel,
    ObjectiveParams,
    ReelParams,
    Scenario,
    ScenarioRanges,
    TetherParams,
)
from .registration import ENV_IDS, register_envs
from .schedule import ScheduledLaw
from .simulate import Deployment, DeploymentResult, SimulationDivergedError, simulate

__version__ = "0.2.0"

register_envs()

__all__ = [
    "ENV_IDS",
    "LLM",
    "LRM",
    "BrakeForce",
    "BrakeInterface",
    "ConstantBrake",
    "Deployment",
    "DeploymentResult",
    "DesignResult",
    "Environment",
    "FollowerParams",
    "LawScale",
    "LeadParams",
    "LineModel",
    "NoBrake",
    "ObjectiveParams",
    "RateSetpoint",
    "ReelLaw",
    "ReelParams",
    "Scenario",
    "ScenarioRanges",
    "ScheduledLaw",
    "SimulationDivergedError",
    "TaperedRateLimit",
    "TetherParams",
    "design",
    "load_design",
    "load_schedule",
    "make_law",
    "simulate",
]
