"""The highway-env autopilot: IDM for speed and MOBIL for lane changes, from privileged state.

This plays the role of the CARLA autopilot in the paper. A persistent ``IDMVehicle`` (the
*brain*) keeps the decision state (target lane, lane-change timer) while its kinematic state is
copied from the ego car before every decision. The brain takes the ego's place in the road's
vehicle list while it decides, so IDM and MOBIL see the traffic exactly as the ego would and never
mistake the ego for a vehicle in front of itself (a shadow that stays beside the ego brakes for
it, which is why a naive shadow controller scores far below the IDMVehicle reference).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from gri_data.errors import GriDataError

#: Tasks where the model does not apply, with the reason given to the user. Measured over 10
#: seeded episodes (benchmarks/autopilot.py): on intersection-v0 highway-env's own IDMVehicle
#: crashes in 20% of episodes and this autopilot in 50%, because IDM follows the vehicle ahead in
#: its lane and has no notion of right of way at a crossing.
UNSUPPORTED_REASON = {
    "intersection-v0": "IDM/MOBIL has no right-of-way logic, so it crashes at the crossing in "
    "half the episodes (see BENCHMARKS.md); record a trained policy with --expert policy:PATH instead",
    "parking-v0": "parking is a goal-reaching task with no lanes to follow",
}


class ExpertError(GriDataError, ValueError):
    """An expert cannot drive this env."""


@dataclass
class IdmSettings:
    """Settings of the autopilot.

    Attributes:
        target_speed: Desired speed in m/s. None keeps highway-env's upper reward speed (30 m/s on
            highway), which is what the ``high_speed_reward`` pays for.
        lane_change: Whether MOBIL may change lanes.
    """

    target_speed: float | None = None
    lane_change: bool = True


class IdmAutopilot:
    """Returns highway-env ``ContinuousAction`` commands, normalised to [-1, 1]."""

    name = "idm"

    def __init__(self, settings: IdmSettings | None = None) -> None:
        """Create an autopilot; it binds to an env on :meth:`reset`."""
        self.settings = settings or IdmSettings()
        self._brain: Any = None
        self._env: Any = None

    def reset(self, env: gym.Env, seed: int | None = None) -> None:
        """Bind to ``env`` after its reset; a new brain starts in the ego's lane.

        Raises:
            ExpertError: if the env is not a supported highway-env task with continuous actions.
        """
        from highway_env.envs.common.action import ContinuousAction
        from highway_env.vehicle.behavior import IDMVehicle

        base: Any = env.unwrapped
        env_id = env.spec.id if env.spec else type(base).__name__
        if env_id in UNSUPPORTED_REASON:
            raise ExpertError(f"the idm expert cannot drive {env_id}: {UNSUPPORTED_REASON[env_id]}")
        if not isinstance(getattr(base, "action_type", None), ContinuousAction):
            raise ExpertError(f"the idm expert needs highway-env's ContinuousAction on {env_id}")
        ego = base.vehicle
        speed_range = base.config.get("reward_speed_range", [20, 30])
        target = self.settings.target_speed or float(speed_range[1])
        self._brain = IDMVehicle(
            base.road,
            ego.position.copy(),
            heading=ego.heading,
            speed=ego.speed,
            target_lane_index=ego.lane_index,
            target_speed=target,
            route=getattr(ego, "route", None),
            enable_lane_change=self.settings.lane_change,
        )
        self._env = base

    def settings_json(self) -> dict[str, Any]:
        """The settings, for metadata."""
        return {
            "target_speed": self.settings.target_speed,
            "lane_change": self.settings.lane_change,
        }

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The next (acceleration, steering) command in the action space's [-1, 1] units."""
        base = self._env
        ego, brain = base.vehicle, self._brain
        brain.position = ego.position.copy()
        brain.heading, brain.speed = ego.heading, ego.speed
        brain.lane_index, brain.lane = ego.lane_index, ego.lane
        brain.crashed = ego.crashed
        brain.timer += 1.0 / base.config["policy_frequency"]
        vehicles = base.road.vehicles
        slot = vehicles.index(ego)
        vehicles[slot] = brain
        try:
            brain.act()
        finally:
            vehicles[slot] = ego
        action_type = base.action_type
        accel = brain.action["acceleration"] / action_type.acceleration_range[1]
        steer = brain.action["steering"] / action_type.steering_range[1]
        return np.clip(np.array([accel, steer], np.float32), -1.0, 1.0)
