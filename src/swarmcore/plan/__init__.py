"""From a config to the workflow's DAG: the registry of published artefacts, the code each
stage runs, the config checks and the planner."""

from .planner import Plan, Planner, plan
from .registry import BEYOND_TARGETS, SWEEPS, TARGETS

__all__ = ["BEYOND_TARGETS", "SWEEPS", "TARGETS", "Plan", "Planner", "plan"]
