"""Tools that run from a checkout (the importer, the benches)."""

from pathlib import Path

# The source checkout (solver/tools/ -> .): the benches time its example cases and its C
# ceiling; an installed package has neither.
CHECKOUT = Path(__file__).resolve().parents[2]
