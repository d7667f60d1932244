"""CasADi functions called on numpy arrays through CasADi's buffer interface: no ``DM`` round trip
(about 10 us a call for a small function, where converting inputs and output costs 60-90 us)."""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

__all__ = ["DenseCall"]


class DenseCall:
    """``function(*args)`` for a CasADi function of dense vector inputs and one output, densified; each
    thread gets its own buffers.

    >>> import casadi as ca
    >>> x = ca.SX.sym("x", 2)
    >>> f = DenseCall(ca.Function("f", [x], [ca.jacobian(x * x[0], x)]))
    >>> f(np.array([2.0, 3.0])).tolist()
    [[4.0, 0.0], [3.0, 2.0]]
    """

    def __init__(self, function: ca.Function) -> None:
        if not function.sparsity_out(0).is_dense():
            inputs = function.sx_in()
            function = ca.Function(function.name(), inputs, [ca.densify(function.call(inputs)[0])])
        self.function = function
        self._local = threading.local()

    def __getstate__(self) -> dict:  # (copies and pickles carry the function; buffers are per thread)
        return {"function": self.function}

    def __setstate__(self, state: dict) -> None:
        self.function, self._local = state["function"], threading.local()

    def __call__(self, *args: np.ndarray) -> np.ndarray:
        local = self._local
        if not hasattr(local, "run"):
            local.buffer, local.run = self.function.buffer()
            rows, cols = self.function.size_out(0)
            local.out = np.zeros((cols, rows))  # (CasADi's column-major layout)
            local.buffer.set_res(0, local.out.data)
        inputs = [np.ascontiguousarray(a, dtype=float) for a in args]  # (alive until the call returns)
        for i, a in enumerate(inputs):
            local.buffer.set_arg(i, a.data)
        local.run()
        return local.out.T.copy()
