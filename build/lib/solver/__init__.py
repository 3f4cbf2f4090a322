"""flexsph solver: SPH fluid and flexible structures on OpenCL."""

__version__ = "0.1.0"
