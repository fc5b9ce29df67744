"""The controller's model: the plant's parameters off by relative errors."""
from __future__ import annotations

import numpy as np

from fivebar_params import Params

from .scenario import ModelError

INERTIA_FIELDS = ("I1", "m1", "m2", "I2")  # scaled by (1 + inertia)
PAYLOAD_FIELDS = ("mp",)                    # scaled by (1 + payload)
FRICTION_FIELDS = ("fv", "fc")              # scaled by (1 + friction)


def controller_params(plant: Params, err: ModelError) -> Params:
    """Parameters the controller believes in, from the plant's and the errors."""
    changes: dict[str, float] = {}
    for names, e in ((INERTIA_FIELDS, err.inertia), (PAYLOAD_FIELDS, err.payload),
                     (FRICTION_FIELDS, err.friction)):
        for n in names:
            changes[n] = getattr(plant, n) * (1.0 + e)
    return plant.with_changes(**changes)


def draw(ranges: dict[str, float], seed: int, index: int) -> ModelError:
    """Model error of Monte Carlo sample `index`: uniform in +-range, reproducible
    from (seed, index) alone so that any sample can be redone on its own."""
    rng = np.random.default_rng([seed, index])
    u = rng.uniform(-1.0, 1.0, size=3)
    return ModelError(inertia=float(u[0] * ranges["inertia"]), payload=float(u[1] * ranges["payload"]),
                      friction=float(u[2] * ranges["friction"]))
