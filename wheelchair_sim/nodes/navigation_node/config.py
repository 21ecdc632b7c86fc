"""The navigation node's settings: the mode, the route and goal, the layers' own, the
failsafes' (``docs/navigation_node.md``)."""
from __future__ import annotations

from typing import Literal

import pydantic

from ...config import StrictConfig
from ...drive.profile import DriveProfile
from ...navigation.blending import Arbitration
from ...navigation.collision_monitor import MonitorConfig
from ...navigation.deliberative import DeliberativeConfig
from ...navigation.sequencer import MODE_LEVELS, Mode
from ...navigation.tracking import TrackingGains
from ...navigation.waypoints import WaypointPath

Point = tuple[float, float]


class BlockedDetection(StrictConfig):
    """When commanded wheels that do not turn count as a blocked chair (failsafe ``BLOCKED``).

    The defaults: a wheel commanded at 1 rad/s or more (0.17 m/s at the rim) that turns at less
    than a quarter of that for half a second. The motors follow a command within the profile's
    acceleration in well under 0.1 s, so only a stall lasts that long. The wheels' speeds come
    from WHEEL_ODOM's counts at the chair's encoder resolution (``RunContext.chair``)."""

    min_wheel_speed: pydantic.PositiveFloat = pydantic.Field(1.0, description="rad/s commanded")
    ratio: pydantic.confloat(gt=0.0, lt=1.0) = pydantic.Field(
        0.25, description="measured / commanded below which a wheel counts as stalled")
    after: pydantic.PositiveFloat = pydantic.Field(0.5, description="s of stall before the failsafe")


class NavigationConfig(StrictConfig):
    mode: Literal["autonomous", "shared", "manual"] = "shared"
    r_a: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="R_a level (R_a = level · I); overrides mode")
    arbitration: Literal["collaborative", "blend"] = pydantic.Field(
        "collaborative", description="collaborative: Kelouwani's LQ plan with the human's signal "
                                     "as its input; blend: the baseline, linear policy blending "
                                     "(docs/shared_control.md)")
    blending: Arbitration = pydantic.Field(
        Arbitration(), description="blend: α from the DL's confidence (a clipped linear ramp)")
    waypoints: tuple[Point, ...] = pydantic.Field(
        (), description="the route the human intends, world frame m (a hint; the deliberative "
                        "layer detours round what blocks it); none: the human's own path")
    goal: Point | None = pydantic.Field(
        None, description="where the human is going, world frame m (default: the route's end); "
                          "checked reachable at the start")
    deliberative: DeliberativeConfig = DeliberativeConfig()
    reference_speed: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="m/s along the path; None: the human's commanded speed sets the pace")
    sequencer_period: pydantic.PositiveFloat = pydantic.Field(0.1, description="ΔT, s")
    horizon: pydantic.conint(ge=1, le=2000) = pydantic.Field(
        10, description="M, stages (docs/shared_control.md: what it leaves the human)")
    profile: DriveProfile = DriveProfile()
    tracking: TrackingGains = TrackingGains()
    pose_node_id: pydantic.conint(ge=1, le=127) = 4
    odometry_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        3, description="the node whose WHEEL_ODOM shows the wheels turn (the plant); None: no "
                       "ODOM_LINK and BLOCKED failsafes")
    blocked: BlockedDetection = BlockedDetection()
    collision_monitor: MonitorConfig = pydantic.Field(
        MonitorConfig(), description="the footprint swept along every command, every mode but "
                                     "manual (docs/collision_monitor.md)")
    joystick_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        None, description="listen to this joystick only; unset in a scenario: its one "
                          "scripted_joystick; else the first one heard (noted)")
    required_nodes: tuple[pydantic.conint(ge=1, le=127), ...] = pydantic.Field(
        (3, 4), description="peers without which the chair must not move (plant, estimator)")
    resync_distance: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="m; a chair this far from its plan is planned for afresh from its pose "
                         "(a plan that runs on ahead of a chair held to the human's speed is not "
                         "caught up with: the tracker weaves behind it)")
    resync_heading: pydantic.PositiveFloat = pydantic.Field(1.2, description="rad; likewise")

    @pydantic.field_validator("waypoints")
    @classmethod
    def _a_path_or_none(cls, points: tuple[Point, ...]) -> tuple[Point, ...]:
        if len(points) == 1:
            raise ValueError("a path needs at least two way-points (or none)")
        if points:
            WaypointPath(points)  # coinciding way-points, a cusp: refused with the scenario
        return points

    @pydantic.model_validator(mode="after")
    def _blend_has_no_r_a(self) -> "NavigationConfig":
        if self.arbitration == "blend" and self.r_a is not None:
            raise ValueError("r_a weighs the collaborative plan; arbitration: blend takes its "
                             "share α from the DL's confidence (navigation.blending)")
        return self

    @property
    def r_a_level(self) -> float:
        return self.r_a if self.r_a is not None else MODE_LEVELS[Mode(self.mode)]

    @property
    def fixed_level(self) -> float | None:
        """The R_a level when it does not follow the DL's confidence (shared mode: None)."""
        return None if self.r_a is None and self.mode == "shared" else self.r_a_level

    @property
    def destination(self) -> Point | None:
        """The goal, or the route's end."""
        return self.goal if self.goal is not None else (self.waypoints[-1] if self.waypoints else None)
