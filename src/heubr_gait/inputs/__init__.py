"""Validation of outside input, below the stages.

Case names and fields, the bounds of the work a call or a run may ask for, the Python API's arguments and
the command-line numbers; the one reader of an input file is :mod:`heubr_gait.io.reading`.
"""
