"""The physical world of the pursuit problem: a pymunk arena with walls, the CA and EA bodies,
their sensors and energy, the EA strategies and the fixed-step trial loop (docs/design.md §2).
Imports nothing of the rest of the project."""

from sim.actions import ACTION_NAMES, DIRECTIONS, N_ACTIONS, STAY, Gait
from sim.escape import ESCAPE_STRATEGIES, EscapeStrategy, make_escape_strategy
from sim.params import WorldParams
from sim.sensing import (
    N_STATES,
    NOTHING,
    SENSOR_LAYOUTS,
    STATE_NAMES,
    Sensor,
    SensorLayout,
    inputs_of,
    layout_of,
    state_names,
)
from sim.stepper import StepResult, TrialStepper
from sim.trial import Event, Policy, RandomPolicy, Trajectory, TrialResult, run_trial
from sim.world import CollisionType, World

__all__ = [
    "ACTION_NAMES",
    "DIRECTIONS",
    "ESCAPE_STRATEGIES",
    "NOTHING",
    "N_ACTIONS",
    "N_STATES",
    "SENSOR_LAYOUTS",
    "STATE_NAMES",
    "STAY",
    "CollisionType",
    "EscapeStrategy",
    "Event",
    "Gait",
    "Policy",
    "RandomPolicy",
    "Sensor",
    "SensorLayout",
    "StepResult",
    "Trajectory",
    "TrialResult",
    "TrialStepper",
    "World",
    "WorldParams",
    "inputs_of",
    "layout_of",
    "make_escape_strategy",
    "run_trial",
    "state_names",
]
