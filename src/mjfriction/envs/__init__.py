"""dm_control environments over the testbeds (same plants, same friction code)."""

from .wagon_env import WagonPhysics, WagonTracking, load_wagon

__all__ = ["WagonPhysics", "WagonTracking", "load_wagon"]
