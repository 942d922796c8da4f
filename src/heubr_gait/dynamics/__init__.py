"""Inverse dynamics with contact forces: the force split, its distributions, work and energy."""
