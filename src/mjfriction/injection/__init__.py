"""Friction injection into MuJoCo: one package, two paths that give the same doubles.

* :mod:`.dispatch`: the process-wide :data:`dispatcher` of MuJoCo's user actuator callbacks, the models it
  serves, and the Python reference path (each law's ``update``, the coupled stick solve of
  :mod:`mjfriction.friction.stick`);
* :mod:`.native`: the compiled path (Numba) -- each law's kernel, the coupled stick solve and the bias
  callback, served by the same dispatcher when every law of a model has a kernel.

``from mjfriction.injection import dispatcher`` (and :class:`FrictionBinding`, :class:`Dispatcher`,
:func:`periodic_torque`) are the names the plants use; docs/injection.md describes both paths.
"""

from .dispatch import Dispatcher, FrictionBinding, dispatcher, periodic_torque

__all__ = ["FrictionBinding", "Dispatcher", "dispatcher", "periodic_torque"]
