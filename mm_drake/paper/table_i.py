"""Dynamic parameters of the two arms (Table I of the paper).

The 3-link arm (robot 1) has six lumped parameters c1..c6, the 2-link arm (robot 2) three,
which the paper also calls c4, c5, c6 (Appendix G):

    c1 = m3 lc3^2 + I3,  c2 = m3 l2 lc3,  c3 = m3 l1 lc3,
    c4 = m2 lc2^2 + m3 l2^2 + I2,  c5 = m2 l1 lc2 + m3 l1 l2,
    c6 = m1 lc1^2 + m2 l1^2 + m3 l1^2 + I1.

Parameter sets are immutable; constructing one with a missing or non-finite value raises an
error that names the value.
"""

from __future__ import annotations

import dataclasses as dc
import math


@dc.dataclass(frozen=True)
class ThreeLinkParameters:
    """c1..c6 of robot 1 (kg m^2)."""

    c1: float
    c2: float
    c3: float
    c4: float
    c5: float
    c6: float

    def __post_init__(self):
        _check_finite(self, "three_link")


@dc.dataclass(frozen=True)
class TwoLinkParameters:
    """c4..c6 of robot 2 (kg m^2), the 2-link arm's analogue of robot 1's c4..c6."""

    c4: float
    c5: float
    c6: float

    def __post_init__(self):
        _check_finite(self, "two_link")


@dc.dataclass(frozen=True)
class ModelParameters:
    """The parameters of both arms: a plant (true) or a controller's model (estimated)."""

    three_link: ThreeLinkParameters
    two_link: TwoLinkParameters

    def __post_init__(self):
        for name, kind in (("three_link", ThreeLinkParameters), ("two_link", TwoLinkParameters)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"{name}: must be a {kind.__name__}, got {getattr(self, name)!r}")

    @classmethod
    def from_lists(cls, three_link, two_link) -> ModelParameters:
        """From the sequences (c1..c6) and (c4, c5, c6); lengths are checked."""
        three_link, two_link = list(three_link), list(two_link)
        if len(three_link) != 6:
            raise ValueError(f"three_link: needs 6 values c1..c6, got {len(three_link)}")
        if len(two_link) != 3:
            raise ValueError(f"two_link: needs 3 values c4..c6, got {len(two_link)}")
        return cls(ThreeLinkParameters(*three_link), TwoLinkParameters(*two_link))

    def as_lists(self) -> tuple[list[float], list[float]]:
        return list(dc.astuple(self.three_link)), list(dc.astuple(self.two_link))


def _check_finite(params, prefix: str) -> None:
    for field in dc.fields(params):
        value = getattr(params, field.name)
        try:
            ok = math.isfinite(float(value))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{prefix}.{field.name}: must be a finite number, got {value!r}")
        object.__setattr__(params, field.name, float(value))


def with_payload(params: ModelParameters, mass: float) -> ModelParameters:
    """The parameters with a point mass at the common tip, half on each arm's last link (at its
    end: 0.5 m from robot 1's third joint and from robot 2's second joint)."""
    (l1, l2, l3), (k1, k2) = LINK_LENGTHS
    m1, m2 = 0.5 * mass, 0.5 * mass
    a, b = params.three_link, params.two_link
    three = ThreeLinkParameters(
        c1=a.c1 + m1 * l3 * l3,
        c2=a.c2 + m1 * l2 * l3,
        c3=a.c3 + m1 * l1 * l3,
        c4=a.c4 + m1 * l2 * l2,
        c5=a.c5 + m1 * l1 * l2,
        c6=a.c6 + m1 * l1 * l1,
    )
    two = TwoLinkParameters(c4=b.c4 + m2 * k2 * k2, c5=b.c5 + m2 * k1 * k2, c6=b.c6 + m2 * k1 * k1)
    return dc.replace(params, three_link=three, two_link=two)


# Table I, "True": what the simulated plant uses.
TABLE_I_TRUE = ModelParameters.from_lists(
    (0.313, 0.625, 0.625, 4.168, 5.00, 9.168), (0.313, 0.625, 4.168)
)

# Table I, "Estimated": the nominal model of the controller (".05" read as 0.05). Not a
# physical set: c4 c6 - c5^2 < 0 for robot 1, so its M1 is indefinite at some q.
TABLE_I_ESTIMATED = ModelParameters.from_lists(
    (0.25, 0.40, 0.05, 1.95, 8.30, 11.00), (0.10, 0.40, 5.50)
)

# A physical arm set that reproduces TABLE_I_TRUE exactly (m1 is free: there is no gravity).
# Lengths l, masses m, centre-of-mass offsets lc from each joint, inertias about the COM Izz.
LINK_LENGTHS = ((1.0, 1.0, 0.5), (1.0, 0.5))
BASE_POSITIONS = ((0.0, 0.0), (1.0, 0.0))
PHYSICAL_ARMS = {
    "three_link": dict(m=(5.0, 5.0, 2.5), lc=(0.5, 0.5, 0.25), Izz=(0.418, 0.418, 0.15675)),
    "two_link": dict(m=(5.0, 2.5), lc=(0.5, 0.25), Izz=(0.418, 0.15675)),
}
