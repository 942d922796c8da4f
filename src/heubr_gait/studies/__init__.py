"""The studies that search with the envelope, above it.

The B and C parameter sets and their robustness sample, each robot's searched sets, each case's verdicts and
the robots compared.
"""
