"""Exploration planning: pure functions of the known map and the robots' positions."""
