"""The case format: pydantic models, the one source of truth."""
