"""Package data of truck_env (read with :mod:`importlib.resources`, so it works from a wheel)."""
