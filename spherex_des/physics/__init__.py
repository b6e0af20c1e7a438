"""Mobility and consumables: pure functions, no simpy."""
