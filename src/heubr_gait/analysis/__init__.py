"""The paper's analysis: cases, comparison, claims, robustness, limits, the robots compared."""
