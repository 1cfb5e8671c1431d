"""mjfriction: a MuJoCo testbed for friction modelling and friction compensation."""

__version__ = "0.1.0"
