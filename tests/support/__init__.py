"""Helpers the test modules share (the fixtures are in tests/conftest.py)."""
