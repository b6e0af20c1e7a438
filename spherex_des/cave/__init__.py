"""Cave maps and sensing: numpy occupancy grids, no simpy."""
