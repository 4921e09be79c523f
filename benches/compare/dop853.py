"""The baseline of the single-trajectory benchmark: SciPy's DOP853 on the
paper's Case I run to t = 200 at rtol 1e-10, atol 1e-12 (best of 20 runs)."""
import time

import numpy as np
from scipy.integrate import solve_ivp

I = np.array([4.0, 1.5, 1.0])


def f(_t, x):
    w = x / I
    return np.cross(x, w) + np.dot(w, x) * w - np.dot(w, w) * x


x0 = np.array([-0.1, 0.2, 0.175])
best = float("inf")
for _ in range(20):
    start = time.perf_counter()
    sol = solve_ivp(f, (0.0, 200.0), x0, method="DOP853", rtol=1e-10, atol=1e-12)
    best = min(best, time.perf_counter() - start)
print(f"scipy_dop853_rhs_evals {sol.nfev}")
print(f"scipy_dop853_wall_ms {best * 1e3:.4f}")
print("scipy_dop853_end {:.15e} {:.15e} {:.15e}".format(*sol.y[:, -1]))
