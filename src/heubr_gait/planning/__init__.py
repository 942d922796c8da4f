"""Gait planning: gait parameters, contact phases, C2 splines, leg geometry, the cycle and its check."""
