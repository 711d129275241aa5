"""Worked examples of your own compensator in the loop (mm_drake.systems.custom): `integral` (v' = k
Delta_v, a system with state) and `feedback` (extra PD feedback, a system without state), each
with a config beside it (`mm-drake run --config mm_drake/examples/integral.yaml ...`)."""
