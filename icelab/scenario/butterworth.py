"""A Butterworth high-pass in second-order sections and a zero-phase filter, without importing scipy.signal
(about 0.5 s in a fresh process) for the chatter metric.

butter_highpass_sos(order, cutoff_hz, fs_hz) = scipy.signal.butter(order, cutoff_hz, "highpass", fs=fs_hz,
output="sos") and sosfiltfilt(sos, x) = scipy.signal.sosfiltfilt(sos, x) (odd padding of 3 (2 n_sections + 1)
samples, sosfilt_zi initial conditions, forward then backward) for 1-D x: the same numpy operations in the same
order (scipy 1.17: buttap, lp2hp_zpk, bilinear_zpk, zpk2sos "nearest", lfilter_zi, _sosfilt), so the same
bits; tests/test_startup.py holds them to scipy's.
"""

from __future__ import annotations

import functools

import numpy as np
from numba import njit


def _poly(roots) -> np.ndarray:
    """np.poly of the roots by repeated convolution (scipy.signal._polyutils.poly); real for conjugate pairs."""
    roots = np.asarray(roots)
    a = np.ones((1,), dtype=roots.dtype)
    one = np.ones_like(roots[0])
    for r in roots:
        a = np.convolve(a, np.stack((one, -r)), mode="full")
    if np.iscomplexobj(a) and np.all(np.sort(roots.imag) == np.sort(np.conj(roots).imag)):
        a = np.real(a).copy()
    return a


@functools.lru_cache(maxsize=32)
def butter_highpass_sos(order: int, cutoff_hz: float, fs_hz: float) -> np.ndarray:
    """(order / 2, 6) second-order sections [b0 b1 b2 1 a1 a2] of the digital Butterworth high-pass (even order).
    Designed once per (order, cutoff, rate) in a process; the array is read-only."""
    if order < 2 or order % 2:
        raise ValueError(f"the high-pass order must be even and at least 2, not {order}")
    wn = np.asarray(cutoff_hz, dtype=np.float64) / (fs_hz / 2)
    if not 0.0 < wn < 1.0:
        raise ValueError(f"the cutoff must be in (0, fs/2) = (0, {fs_hz / 2:g}) Hz, not {cutoff_hz:g}")
    m = np.arange(-order + 1, order, 2, dtype=np.float64)
    p = -np.exp(1j * np.pi * m / (2 * order))  # analog prototype (buttap), no zeros, gain 1
    warped = float(2 * 2.0 * np.tan(np.pi * wn / 2.0))  # pre-warped (fs = 2 normalised)
    z = np.zeros(order)  # lp2hp: the zeros at infinity go to the origin
    k = 1.0 * np.real(np.prod(-np.asarray([], dtype=np.float64)) / np.prod(-p))
    p = warped / p
    fs2 = 4.0  # bilinear transform, fs = 2
    k = k * np.real(np.prod(fs2 - z) / np.prod(fs2 - p))
    z, p = (fs2 + z) / (fs2 - z), (fs2 + p) / (fs2 - p)
    # zpk2sos, pairing "nearest": poles by conjugate pair (upper halves), the one nearest the unit circle last
    upper = p[np.lexsort((abs(p.imag), p.real))]
    upper = (upper[upper.imag > 0] + upper[upper.imag < 0].conj()) / 2  # scipy averages pairs (here exact)
    sos = np.zeros((order // 2, 6))
    for si in range(order // 2 - 1, -1, -1):
        worst = int(np.argmin(np.abs(1 - np.abs(upper))))
        p1 = upper[worst]
        upper = np.delete(upper, worst)
        sos[si, :3] = np.multiply(np.asarray(1.0), _poly(np.asarray(z[:2])))  # two of the zeros (all at z = 1)
        sos[si, 3:] = _poly(np.asarray([p1, p1.conj()]))
        z = z[2:]
    sos[0][:3] *= k
    sos.flags.writeable = False
    return sos


def _lfilter_zi(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """scipy.signal.lfilter_zi for a0 = 1: the steady state of a unit step (transposed direct form II)."""
    n = len(a)
    companion = np.zeros((n - 1, n - 1))
    companion[0, :] = -a[1:] / (1.0 * a[0:1])
    companion[np.arange(1, n - 1), np.arange(0, n - 2)] = 1
    return np.linalg.solve(np.eye(n - 1) - companion.T, b[1:] - a[1:] * b[0])


def sosfilt_zi(sos: np.ndarray) -> np.ndarray:
    """(n_sections, 2) initial states of the cascade's step response (scipy.signal.sosfilt_zi)."""
    sos = np.ascontiguousarray(sos, dtype=np.float64)
    return _sosfilt_zi(sos.shape, sos.tobytes())


@functools.lru_cache(maxsize=32)
def _sosfilt_zi(shape: tuple[int, ...], sos_bytes: bytes) -> np.ndarray:
    """sosfilt_zi once per filter in a process (a run's chatter metric filters three rates); read-only."""
    sos = np.frombuffer(sos_bytes).reshape(shape)
    zi, scale = np.empty((sos.shape[0], 2)), 1.0
    for s in range(sos.shape[0]):
        b, a = sos[s, :3], sos[s, 3:]
        if a[0] != 1.0:
            raise ValueError("second-order sections need a0 = 1")
        zi[s] = scale * _lfilter_zi(b, a)
        scale *= np.sum(b) / np.sum(a)
    zi.flags.writeable = False
    return zi


@njit(cache=True)
def _sosfilt(sos, x, zi):
    """scipy.signal.sosfilt on 1-D x with states zi (n_sections, 2), updated in place: the operations of
    scipy's _sosfilt in its order."""
    y = np.empty_like(x)
    for n in range(x.shape[0]):
        x_cur = x[n]
        for s in range(sos.shape[0]):
            x_new = sos[s, 0] * x_cur + zi[s, 0]
            zi[s, 0] = sos[s, 1] * x_cur - sos[s, 4] * x_new + zi[s, 1]
            zi[s, 1] = sos[s, 2] * x_cur - sos[s, 5] * x_new
            x_cur = x_new
        y[n] = x_cur
    return y


def sosfiltfilt(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Zero-phase (forward then backward) filtering of 1-D x, odd-extended by 3 (2 n_sections + 1) samples at
    each end (fewer where a section's b2 and a2 are 0), as scipy.signal.sosfiltfilt with its defaults."""
    sos = np.ascontiguousarray(sos, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    edge = 3 * ntaps
    if len(x) <= edge:
        raise ValueError(f"The length of the input vector x must be greater than padlen, which is {edge}.")
    ext = np.concatenate((2 * x[0:1] - x[edge:0:-1], x, 2 * x[-1:] - x[-2 : -(edge + 2) : -1]))
    zi = sosfilt_zi(sos)
    y = _sosfilt(sos, ext, zi * ext[0:1])
    y = _sosfilt(sos, np.ascontiguousarray(y[::-1]), zi * y[-1:])[::-1]
    return y[edge:-edge]
