"""The paper's pair only: Table I and Appendix G's closed form."""
