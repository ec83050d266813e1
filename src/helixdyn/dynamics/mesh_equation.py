"""The scalar equation of one nonlinear time step (`nonlinear_step`): the mesh force W_{n+1} from the step's state
without mesh force, on the LTCA's force table or a linear law. One source for both step loops: the interpreted one
calls `solve_mesh` on lists, `nonlinear_compiled` compiles it with numba on arrays.
"""
from __future__ import annotations

import math


def solve_mesh(i, dy, dvy, sq, sv, c, start, step, force, end_slope, lin_k, lin_e, W):
    """δ_{n+1} from δ = δ_y − s_q W, δ̇ = δ̇_y − s_v W and W = W_e(θ_i, δ) + c δ̇ while in contact, on the force
    table (``start`` .. ``end_slope``) or, when ``lin_k`` is not empty, the linear law k (δ − e) + c δ̇.

    In W the residual R(W) = W − f(W), f(W) = W_e(δ(W)) + c δ̇(W), is increasing (W_e non-decreasing in δ,
    s_q, s_v > 0) and piecewise linear on the δ grid, so Newton from the previous step's W (``W``), kept inside
    a bracket, ends in a few iterations. Returns (δ, W, in contact). Plain Python on sequences: `run_period`
    passes lists (the interpreter's fastest indexing), `nonlinear_compiled` compiles this same function on arrays.
    """
    if len(lin_k):  # linear law: one linear equation
        k = lin_k[i]
        W = (k * (dy - lin_e[i]) + c * dvy) / (1.0 + k * sq + c * sv)
        return dy - sq * W, W, True
    s0 = start[i]
    if dy <= s0:  # apart even without mesh force
        return dy, 0.0, False
    st = step[i]
    row = force[i]
    G = len(row)
    lo, hi = -math.inf, math.inf
    touch = False
    for _ in range(100):
        d = dy - sq * W
        x = (d - s0) / st
        if x <= 0.0:
            fw, sl, touch = 0.0, 0.0, False
        else:
            touch = True
            if x >= G - 1:
                sl = end_slope[i]
                fw = row[G - 1] + sl * (d - s0 - (G - 1) * st)
            else:
                g = int(x)
                f0 = row[g]
                sl = (row[g + 1] - f0) / st
                fw = f0 + (x - g) * st * sl
            fw += c * (dvy - sv * W)
        R = W - fw
        if abs(R) <= 1e-9 * (abs(W) + 1e-3):
            break
        if R > 0:
            hi = W
        else:
            lo = W
        Wn = W - R / (1.0 + sl * sq + (c * sv if touch else 0.0))
        if not lo < Wn < hi:
            if lo > -math.inf and hi < math.inf:
                Wn = 0.5 * (lo + hi)
            elif hi < math.inf:
                Wn = hi - abs(R) - 1.0
            else:
                Wn = lo + abs(R) + 1.0
        W = Wn
    return dy - sq * W, W, touch
