"""flexsph's simulation service: a REST job queue over `python -m solver run`."""
