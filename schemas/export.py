"""Write the case's JSON Schema from the pydantic model (`python -m schemas.export`):
schemas/case.schema.json. The service's OpenAPI document is service/openapi.py's."""

from __future__ import annotations

import json
from pathlib import Path

from schemas.case import Case

SCHEMA_PATH = Path(__file__).with_name("case.schema.json")


def case_schema_text() -> str:
    return json.dumps(Case.model_json_schema(), indent=2, sort_keys=True) + "\n"


def main() -> None:
    SCHEMA_PATH.write_text(case_schema_text())
    print(f"wrote {SCHEMA_PATH}")


if __name__ == "__main__":
    main()
