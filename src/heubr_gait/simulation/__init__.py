"""Closing the loop: strict replay of the planned torques and MuJoCo walking."""
