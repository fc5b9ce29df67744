"""Vendor-unit profiles of the virtual drives: what a drive family's objects mean.

Each profile states the units a drive reports and the identity it answers with; the bench's
config must say the same (``[cia402]`` velocity_unit, rated_torque, vendor_id ...), or the
master refuses (identity, 0x60A9) or the crossing goes wrong (the tests check both).
The figures are made up for the tests; the unit conventions follow public manuals
(controller/bench/README.md names the sections)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Profile:
    name: str
    vendor_id: int
    product_code: int
    revision: int
    counts: int                 # position units (increments) per motor revolution
    velocity_si: int | None     # 0x60A9 (None: the object is absent)
    velocity_per_rad_s: float   # velocity actual units per motor rad/s
    rated_Nm: float             # what the per-mille of 0x6071/0x6077 refer to (motor side)
    rated_raw: int              # what 0x6076 reads
    encoder_res: bool = True    # 0x608F present
    device_type: int = 0x00020192  # 402 profile, servo drive


def _rpm(scale: float) -> float:  # units per rad/s for 'scale' rpm per unit
    return 60.0 / (2 * math.pi) / scale


PROFILES: dict[str, Profile] = {
    # the bench's reference: counts/s, 0x6076 in mN.m, no 0x60A9
    "generic": Profile("generic", 0x00000000, 0x00000402, 1, 131072, None, 131072 / (2 * math.pi),
                       1.5, 1500),
    # velocity in 0.001 rpm declared in 0x60A9 (0xFDB44700), 0x6076 in mN.m, 0x608F present,
    # 20-bit encoders (the Synapticon / Nanotec object conventions)
    "rpm": Profile("rpm", 0x000022D2, 0x00004C01, 0x00010002, 1 << 20, 0xFDB44700, _rpm(0.001),
                   0.8, 800),
    # counts/s, but 0x6076 is not what the per-mille refer to (Nanotec: the rated current
    # 203Bh:01 is): 0x6076 reads 0, the config gives rated_torque explicitly
    "explicit-rated": Profile("explicit-rated", 0x0000026C, 0x00000B01, 3, 16384, 0x00B50300,
                              16384 / (2 * math.pi), 0.25, 0),
}
