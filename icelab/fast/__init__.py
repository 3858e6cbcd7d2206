"""The fast path: the closed loop compiled with numba, checked against the readable reference path."""
