"""Control design that controllers and observers share (no controller lives here).

* :mod:`.linear` -- zero-order-hold discretisation, pole placement and the discrete LQR (python-control),
  and :func:`~.linear.portable`, a designed gain rounded so that it is the same on any machine;
* :mod:`.differencing` -- velocities from prefiltered position differences (P2's direct differences);
* :mod:`.pid_tuning` -- the step design of a discrete PID with acceleration feed-forward (P4's benchmark);
* :mod:`.cache` -- the disk cache of such designs.
"""
