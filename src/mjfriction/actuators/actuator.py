"""A servo's every firmware and motor constant as one value: what the servo bench, the identification and the
engine plugin's export run (built from a description, :meth:`mjfriction.actuators.Description.actuator`)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Actuator"]


@dataclass(frozen=True)
class Actuator:
    """The servo of the bench: its description's name and firmware mode, and every firmware and motor constant
    (the rest of the bench, mass, length, kp and supply, comes from each log). Build one from a description,
    :meth:`mjfriction.actuators.Description.actuator`, so that nothing is another servo's default."""

    name: str  # the actuator description's name (models/servo_pendulum/actuators/<name>.toml, or a user's file)
    mode: str = "voltage"  # the firmware loop (mjfriction.actuators.MODES)
    kt: float = 1.0  # N·m/A
    R: float = 1.0  # ohm
    armature: float = 0.0  # kg·m²
    q_offset: float = 0.0  # rad: gravity sees q + q_offset
    error_gain_ratio: float = 1.0
    error_gain: float = 0.0  # duty per rad per unit of kp
    max_duty: float = 1.0
    vin: float | None = None  # V; None: the log's vin (the description's where the log has none)
    goal_rate: float = 0.0  # rad/s; 0: no limiter
    current_limit: float = 0.0  # A; 0: none
    damping: float | None = None  # the PD modes' damping; None: the log's (the description's where it has none)
    max_current: float = 0.0  # A
    max_torque: float = 0.0  # N·m
    torque_ratio: float = 1.0
    latency: float = 0.0  # s: the goal reaches the loop this long after it was sent
    encoder_counts: float = 0.0  # per turn (0: not known)
    ff_coulomb: float = 0.0  # N·m: a friction feed-forward in the loop (a compensator; 0: the firmware alone)
    ff_viscous: float = 0.0  # N·m·s/rad
    default_vin: float | None = None  # V: the description's supply, where a log declares none
    default_damping: float = 0.0  # the description's damping, where a log declares none
    file: str = ""  # the description's file where it is a user's (not shipped): what a params file names
