"""Mirror relays: beam budget, line of sight, placement policies, sun and trail (pure maths, no simpy)."""
