"""SimPy processes: robots, the team's turn-taking, the mission and fault injection."""
