"""Evaluation kernels: tensor-product B-splines of degree 1 (multilinear) or 3 (cubic) on plain arrays.

Both interpolators are B-splines: degree 1 with the grid values as coefficients is exactly multilinear
interpolation; degree 3 uses not-a-knot interpolating coefficients precomputed in `model.py`.
The kernels are ``numba.njit(cache=True)`` (numba is a core dependency).
No fastmath: with it, results depended on which array-layout specialisation a process happened to
compile first, so the same run differed in the last bits between a fresh worker and a long-lived process.

Packed layout (built by `model.pack`), axes: 0 alpha, 1 beta, 2+i delta of effector i.
- ``knots`` flat; axis ``a`` uses ``knots[koff[a] : koff[a] + ncoef[a] + k + 1]``.
- ``coefs`` flat, channel-last: table entry (i, j, l, ch) at ``off + ((i*n1 + j)*n2 + l)*nch + ch``.
- ``tabs`` rows ``[ndim, ax0, ax1, ax2, off, jcol1, jcol2]``: ndim 2 is the base (alpha, beta);
  ndim 3 an increment (alpha, beta, delta_e; jcol2 = e) or an interaction (alpha, delta_a, delta_b;
  jcol1 = a, jcol2 = b). ``damp_off`` is the offset of the 5-channel 1-D damping spline in alpha.
"""

from __future__ import annotations

import numpy as np
from numba import njit  # a core dependency: the kernels are never run as plain Python

N_AX_FIXED = 2  # alpha, beta


@njit(cache=True, inline="always")
def find_span(x, t, t0, k, n, hint=-1):
    """(x clipped to the knot span, mu): t[mu] <= x < t[mu+1], mu in [k, n-1]; at the upper end mu = n-1.
    hint: a guess of mu (the last call's, say), taken when its interval holds x: the same mu, without the
    search (knots do not decrease, so no larger mu has t[mu] <= x)."""
    lo, hi = t[t0 + k], t[t0 + n]
    if x < lo:
        x = lo
    elif x > hi:
        x = hi
    if x >= hi:
        mu = n - 1
    elif k <= hint <= n - 1 and t[t0 + hint] <= x < t[t0 + hint + 1]:
        mu = hint
    else:
        a, b = k, n - 1
        while a < b:  # largest mu with t[mu] <= x
            m = (a + b + 1) // 2
            if t[t0 + m] <= x:
                a = m
            else:
                b = m - 1
        mu = a
    return x, mu


@njit(cache=True, inline="always")
def raise_degree(x, t, t0, mu, j, B, row):
    """One Cox-de Boor step (Piegl & Tiller A2.2): B[row, 0..j-1] of degree j-1 -> B[row, 0..j] of degree j."""
    saved = 0.0
    for r in range(j):
        rr = t[t0 + mu + r + 1] - x
        ll = x - t[t0 + mu + 1 - j + r]
        temp = B[row, r] / (rr + ll)
        B[row, r] = saved + rr * temp
        saved = ll * temp
    B[row, j] = saved


@njit(cache=True)
def basis(x, t, t0, k, n, B, dB, row, hint=-1):
    """Nonzero B-spline basis values and derivatives of degree k at x (clipped to the knot span).

    Writes B[row, 0..k], dB[row, 0..k] for coefficients start..start+k and returns start.
    Knot interval: t[mu] <= x < t[mu+1], mu in [k, n-1]; at the upper end mu = n-1 (hint: find_span's).
    """
    x, mu = find_span(x, t, t0, k, n, hint)
    # Cox-de Boor (Piegl & Tiller A2.2); keep the degree k-1 values (<= 3 of them) for the derivative.
    B[row, 0] = 1.0
    q0 = q1 = q2 = 0.0
    for j in range(1, k + 1):
        if j == k:
            q0, q1, q2 = B[row, 0], B[row, 1], B[row, 2]
        raise_degree(x, t, t0, mu, j, B, row)
    # dB_i = k (N_{i,k-1}/(t_{i+k}-t_i) - N_{i+1,k-1}/(t_{i+k+1}-t_{i+1})), i = mu-k+r.
    for r in range(k + 1):
        lower = 0.0
        if r >= 1:
            pl = q0 if r == 1 else (q1 if r == 2 else q2)
            den = t[t0 + mu + r] - t[t0 + mu - k + r]
            if den > 0.0:
                lower = pl / den
        upper = 0.0
        if r < k:
            pu = q0 if r == 0 else (q1 if r == 1 else q2)
            den = t[t0 + mu + r + 1] - t[t0 + mu - k + r + 1]
            if den > 0.0:
                upper = pu / den
        dB[row, r] = k * (lower - upper)
    return mu - k


@njit(cache=True, inline="always")
def _table2(kp, a0, a1, off, B, st, ncoef, coefs, C):
    """Add a 2-D (alpha, beta) table to C."""
    s0, s1, n1 = st[a0], st[a1], ncoef[a1]
    for i in range(kp):
        for j in range(kp):
            w = B[a0, i] * B[a1, j]
            base = off + ((s0 + i) * n1 + s1 + j) * 6
            for c in range(6):
                C[c] += w * coefs[base + c]


@njit(cache=True, inline="always")
def _table3(kp, a0, a1, a2, off, jc1, jc2, B, dB, st, ncoef, coefs, tmp, C, J):
    """Add a 3-D table to C, its axis-2 slope to J[:, jc2] and (if jc1 >= 0) its axis-1 slope to J[:, jc1]."""
    s0, s1, s2, n1, n2 = st[a0], st[a1], st[a2], ncoef[a1], ncoef[a2]
    nl = kp * 6
    for m in range(2 * nl):
        tmp[m] = 0.0
    for i in range(kp):
        for j in range(kp):
            w = B[a0, i] * B[a1, j]
            w1 = B[a0, i] * dB[a1, j]
            base = off + (((s0 + i) * n1 + s1 + j) * n2 + s2) * 6
            if jc1 >= 0:
                for m in range(nl):  # (l, c) are contiguous in coefs
                    v = coefs[base + m]
                    tmp[m] += w * v
                    tmp[nl + m] += w1 * v
            else:
                for m in range(nl):
                    tmp[m] += w * coefs[base + m]
    for l in range(kp):
        b2, d2 = B[a2, l], dB[a2, l]
        for c in range(6):
            v = tmp[l * 6 + c]
            C[c] += b2 * v
            J[c, jc2] += d2 * v
            if jc1 >= 0:
                J[c, jc1] += b2 * tmp[nl + l * 6 + c]


@njit(cache=True, inline="always")
def add_damping(k, B, st, damp_off, coefs, p_hat, q_hat, r_hat, C):
    """Rate damping (Clp, Cmq, Cnr, Clr, Cnp)(alpha), per rad of non-dimensional rate, added to Cl, Cm, Cn."""
    d0 = d1 = d2 = d3 = d4 = 0.0
    for i in range(k + 1):
        w, base = B[0, i], damp_off + (st[0] + i) * 5
        d0 += w * coefs[base]
        d1 += w * coefs[base + 1]
        d2 += w * coefs[base + 2]
        d3 += w * coefs[base + 3]
        d4 += w * coefs[base + 4]
    C[3] += d0 * p_hat + d3 * r_hat
    C[4] += d1 * q_hat
    C[5] += d2 * r_hat + d4 * p_hat


@njit(cache=True)
def evaluate(
    alpha,
    beta,
    delta,
    p_hat,
    q_hat,
    r_hat,
    k,
    knots,
    koff,
    ncoef,
    coefs,
    tabs,
    damp_off,
    B,
    dB,
    st,
    tmp,
    C,
    J,
):
    """Coefficients C (6,) and dC/ddelta J (6, 11) per deg, written in place (see module docstring)."""
    for a in range(koff.shape[0]):
        x = alpha if a == 0 else (beta if a == 1 else delta[a - N_AX_FIXED])
        st[a] = basis(x, knots, koff[a], k, ncoef[a], B, dB, a)
    C[:] = 0.0
    J[:, :] = 0.0
    for it in range(tabs.shape[0]):
        nd, a0, a1, a2, off, jc1, jc2 = (
            tabs[it, 0],
            tabs[it, 1],
            tabs[it, 2],
            tabs[it, 3],
            tabs[it, 4],
            tabs[it, 5],
            tabs[it, 6],
        )
        if nd == 2:
            if k == 3:  # literal loop bounds let the compiler unroll
                _table2(4, a0, a1, off, B, st, ncoef, coefs, C)
            else:
                _table2(2, a0, a1, off, B, st, ncoef, coefs, C)
        elif k == 3:
            _table3(4, a0, a1, a2, off, jc1, jc2, B, dB, st, ncoef, coefs, tmp, C, J)
        else:
            _table3(2, a0, a1, a2, off, jc1, jc2, B, dB, st, ncoef, coefs, tmp, C, J)
    add_damping(k, B, st, damp_off, coefs, p_hat, q_hat, r_hat, C)


def empty_work(n_ax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Scratch arrays B, dB (n_ax, 4), st (n_ax,) int64, tmp (48,) for `evaluate`."""
    return np.zeros((n_ax, 4)), np.zeros((n_ax, 4)), np.zeros(n_ax, dtype=np.int64), np.zeros(48)
