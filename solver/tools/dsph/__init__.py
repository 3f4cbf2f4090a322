"""Importing DualSPHysics GenCase definitions (python -m solver import-dsph)."""
