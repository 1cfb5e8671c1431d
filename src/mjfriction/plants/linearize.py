"""A compiled model's own continuous linearisation: finite differences of ``qacc`` from ``mj_forward``.

``mjd_transitionFD`` gives the *discrete* one-step map of MuJoCo's integrator; a controller designed in
continuous time (or discretised with an exact zero-order hold, as python-control's ``c2d`` does) wants
the continuous ``(A, B)``: here ``dqacc/dq``, ``dqacc/dqd`` and ``dqacc/du`` by central differences at the
operating point, on a copy of the model without its friction actuators (Coulomb terms are not
linearisable; P2 III.B leaves them out the same way). The joints' damping, springs and tendons are in.

An optional square matrix ``T`` maps MuJoCo's coordinates of the listed joints onto the plant's state
coordinates (``p = T q``; e.g. absolute link angles from relative hinges), applied to positions and
velocities alike.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["linearize"]


def linearize(plant, joints: tuple[str, ...], actuator: str, q0=None, T=None,
              eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Continuous ``(A, B)`` of ``plant`` in the state ``[p, p_dot]`` of ``joints`` and the input of ``actuator``.

    ``q0``: the operating point in MuJoCo's coordinates of ``joints`` (default 0); velocities 0.
    """
    from ..injection import dispatcher

    spec = plant.load_spec()
    plant.edit_spec(spec)
    for a in plant.friction_joints.values():
        spec.delete(spec.actuator(a))
    with dispatcher.compiling():
        m = spec.compile()
    d = mujoco.MjData(m)
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints]
    q_adr, v_adr = [int(m.jnt_qposadr[i]) for i in ids], [int(m.jnt_dofadr[i]) for i in ids]
    act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)
    n = len(joints)
    T = np.eye(n) if T is None else np.asarray(T, float)
    Ti = np.linalg.inv(T)
    q_op = np.zeros(n) if q0 is None else np.asarray(q0, float)
    zero = np.zeros(n)

    def qacc(q, qd, u):
        mujoco.mj_resetData(m, d)
        d.qpos[q_adr], d.qvel[v_adr], d.ctrl[act] = q, qd, u
        mujoco.mj_forward(m, d)
        return d.qacc[v_adr].copy()

    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    for j in range(n):
        dq = Ti[:, j] * eps  # a step of the state's coordinate j, in MuJoCo's coordinates
        A[n:, j] = T @ (qacc(q_op + dq, zero, 0.0) - qacc(q_op - dq, zero, 0.0)) / (2 * eps)
        A[n:, n + j] = T @ (qacc(q_op, dq, 0.0) - qacc(q_op, -dq, 0.0)) / (2 * eps)
    B = np.zeros(2 * n)
    B[n:] = T @ (qacc(q_op, zero, eps) - qacc(q_op, zero, -eps)) / (2 * eps)
    return A, B
