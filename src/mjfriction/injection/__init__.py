"""Friction injection into MuJoCo: the book of the models with friction, and the Python reference path.

* :mod:`.dispatch`: the process-wide :data:`dispatcher`: every plant's friction actuators (their addresses), and
  MuJoCo's user actuator callbacks for the models whose friction is not the engine plugin's (a law written in
  Python, or ``run.injection = "python"``): each law's ``update`` and the coupled stick solve of
  :mod:`mjfriction.friction.stick`, the readable reference the engine plugin (:mod:`mjfriction.engine`) is
  tested against bit for bit;
* :mod:`.native`: MuJoCo's ``mj_step`` called from compiled code, for the identification's replay.

``from mjfriction.injection import dispatcher`` (and :class:`FrictionBinding`, :class:`Dispatcher`,
:func:`periodic_torque`) are the names the plants use; docs/injection.md describes both paths.
"""

from .dispatch import Dispatcher, FrictionBinding, dispatcher, periodic_torque

__all__ = ["FrictionBinding", "Dispatcher", "dispatcher", "periodic_torque"]
