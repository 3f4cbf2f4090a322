"""Investigations whose result is a figure now recorded in docs/ (each module's docstring
says which): kept so that the figure can be reproduced, not part of make validate."""
