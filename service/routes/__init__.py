"""The service's routes, one module per group; each adds its routes to a router."""
