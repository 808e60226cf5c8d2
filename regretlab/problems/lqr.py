"""The LQR supervisor of Section 10's linear experiments: K = −K_lqr from python-control's discrete LQR."""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def lqr_supervisor(sys_or_A, B=None, Q=None, R=None) -> np.ndarray:
    """Supervisor gain K = −K_lqr of the discrete LQR (so that u* = K s is the LQR control).

    The one LQR helper of the package: ``control.dlqr`` with its scipy Riccati solver pinned
    (``method="scipy"``), so that the gain does not depend on whether slycot is installed.

    Parameters
    ----------
    sys_or_A : control.StateSpace or array_like
        A discrete-time ``StateSpace`` (its A and B are used; then ``B`` is omitted) or the m × m matrix A.
    B : array_like, optional
        The m × p input matrix, when ``sys_or_A`` is A.
    Q, R : array_like, optional
        State and input weights of the cost Σ sᵀQs + uᵀRu (default I_m, I_p).

    Returns
    -------
    numpy.ndarray
        K, shape (p, m): ``-control.dlqr(A, B, Q, R)[0]``.

    Raises
    ------
    InputError
        When the Riccati equation has no stabilizing solution (e.g. (A, B) not stabilizable) or the
        shapes do not match.
    """
    import control

    if B is None:
        A, B = np.asarray(sys_or_A.A, dtype=float), np.asarray(sys_or_A.B, dtype=float)
    else:
        A, B = np.asarray(sys_or_A, dtype=float), np.asarray(B, dtype=float)
    Q = np.eye(A.shape[0]) if Q is None else Q
    R = np.eye(B.shape[1]) if R is None else R
    try:
        K_lqr, _, _ = control.dlqr(A, B, Q, R, method="scipy")
    except (np.linalg.LinAlgError, ValueError, control.ControlArgument) as exc:
        raise InputError(f"no LQR gain for A of shape {A.shape}, B of shape {B.shape}: {exc}") from exc
    return -np.asarray(K_lqr)
