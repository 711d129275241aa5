"""Physical arm sets for the dynamics tests, and their lumped constants (not a test module).

`lumped_parameters` applies the formulas of mm_drake/paper/table_i.py's docstring (Appendix G) to a
physical set; robot 2 uses the same formulas with no third link.

PAPER_ARMS is mm_drake.paper.table_i' set that reproduces Table I "True". It is degenerate as a
test: l1 = l2 makes c2 = c3 for any masses, and robot 1's c1, c2, c4 equal robot 2's c4, c5, c6,
so a formula that swaps those constants still passes on it. DISTINCT_ARMS has l1 != l2 and
distinct masses, COM offsets and inertias: its nine lumped constants differ pairwise by at
least 10 % (11 %: c5 against robot 2's c6; tests/test_dynamics_oracle.py checks it), so a
swapped constant or a lost term shows.
"""

from __future__ import annotations

from mm_drake.paper.table_i import BASE_POSITIONS, LINK_LENGTHS, PHYSICAL_ARMS, ModelParameters

PAPER_ARMS = {"lengths": LINK_LENGTHS, "bases": BASE_POSITIONS, **PHYSICAL_ARMS}

# Lengths l (m), masses m (kg), COM offsets lc from each joint (m), inertias Izz about the COM
# (kg m^2), base positions (m).
DISTINCT_ARMS = {
    "lengths": ((1.1, 0.8, 0.45), (0.9, 0.55)),
    "bases": ((0.0, 0.0), (1.2, 0.1)),
    "three_link": {"m": (4.3, 3.1, 1.7), "lc": (0.55, 0.37, 0.21), "Izz": (0.29, 0.17, 0.061)},
    "two_link": {"m": (2.9, 2.2), "lc": (0.42, 0.28), "Izz": (0.15, 0.06)},
}


def lumped_parameters(arms: dict) -> ModelParameters:
    """c1..c6 of robot 1 and c4..c6 of robot 2 from lengths l, masses m, COM offsets lc and
    central inertias Izz (the last link's length does not enter)."""
    (m1, m2, m3), (lc1, lc2, lc3), (I1, I2, I3) = (
        arms["three_link"][k] for k in ("m", "lc", "Izz")
    )
    l1, l2, _ = arms["lengths"][0]
    three = (
        m3 * lc3**2 + I3,
        m3 * l2 * lc3,
        m3 * l1 * lc3,
        m2 * lc2**2 + m3 * l2**2 + I2,
        m2 * l1 * lc2 + m3 * l1 * l2,
        m1 * lc1**2 + m2 * l1**2 + m3 * l1**2 + I1,
    )
    (n1, n2), (kc1, kc2), (J1, J2) = (arms["two_link"][k] for k in ("m", "lc", "Izz"))
    k1, _ = arms["lengths"][1]
    two = (n2 * kc2**2 + J2, n2 * k1 * kc2, n1 * kc1**2 + n2 * k1**2 + J1)
    return ModelParameters.from_lists(three, two)
