"""Radio mesh: link models and routing (pure), and the SimPy transport."""
