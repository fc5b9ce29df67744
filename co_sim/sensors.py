"""Sensor and actuator models between the plant and the controller.

Encoder quantization and optional Gaussian noise (fixed seed) on the measured
joint angles, velocity from the plant or by backward difference of the
measured angles, torque saturation at the drive limit, and a delay of N control
periods between the measurement and the torque reaching the plant. They live in the
master, so the controller FMU and the binding see exactly the same inputs.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np


class Encoder:
    """Measured joint angles and velocities from the plant's true ones."""

    def __init__(self, counts_per_rev: int, noise_std: float, seed: int, period: float,
                 velocity: str) -> None:
        if velocity not in ("plant", "difference"):
            raise ValueError(f"[sensor] velocity = {velocity!r} must be 'plant' or 'difference'")
        self.res = 2 * math.pi / counts_per_rev if counts_per_rev > 0 else 0.0
        self.noise_std = noise_std
        self.rng = np.random.default_rng(seed)
        self.period = period
        self.velocity = velocity
        self.prev: tuple[float, float] | None = None

    def _angle(self, q: float) -> float:
        if self.noise_std > 0.0:
            q += float(self.rng.normal(0.0, self.noise_std))
        if self.res > 0.0:
            q = round(q / self.res) * self.res
        return q

    def measure(self, q1: float, q2: float, qd1: float, qd2: float) -> tuple[float, float, float, float]:
        """(q1, q2, qd1, qd2) as the controller sees them at this sample."""
        m1, m2 = self._angle(q1), self._angle(q2)
        if self.velocity == "difference" and self.prev is not None:
            v1 = (m1 - self.prev[0]) / self.period
            v2 = (m2 - self.prev[1]) / self.period
        else:  # plant velocity (also the first sample of a difference: the known initial rate)
            v1, v2 = qd1, qd2
        self.prev = (m1, m2)
        return m1, m2, v1, v2


class Actuator:
    """Saturation at +-tau_max of the demanded torque, then a delay line to the plant."""

    def __init__(self, delay_steps: int, tau_max: float) -> None:
        self.line: deque[tuple[float, float]] = deque([(0.0, 0.0)] * delay_steps)
        self.tau_max = tau_max

    def command(self, tau1: float, tau2: float) -> tuple[float, float, int]:
        """The torques sent this sample (clipped) and whether either was clipped."""
        lim = self.tau_max
        sat = int(abs(tau1) > lim or abs(tau2) > lim)
        return max(-lim, min(lim, tau1)), max(-lim, min(lim, tau2)), sat

    def delay(self, tau1: float, tau2: float) -> tuple[float, float]:
        """Push this sample's command; returns the torques that reach the plant now."""
        self.line.append((tau1, tau2))
        return self.line.popleft()
