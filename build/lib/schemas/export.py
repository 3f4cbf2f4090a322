"""Write the exported schemas from the pydantic models (`python -m schemas.export`):
schemas/case.schema.json (the case) and schemas/openapi.json (the service's API)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from schemas.case import Case

SCHEMA_PATH = Path(__file__).with_name("case.schema.json")
OPENAPI_PATH = Path(__file__).with_name("openapi.json")


def case_schema_text() -> str:
    return json.dumps(Case.model_json_schema(), indent=2, sort_keys=True) + "\n"


def openapi_text() -> str:
    from service.app import create_app
    from service.settings import Settings

    with tempfile.TemporaryDirectory() as tmp:
        app = create_app(Settings(data_dir=Path(tmp), embedded_worker=False))
        return json.dumps(app.openapi(), indent=2, sort_keys=True) + "\n"


def main() -> None:
    SCHEMA_PATH.write_text(case_schema_text())
    OPENAPI_PATH.write_text(openapi_text())
    print(f"wrote {SCHEMA_PATH} and {OPENAPI_PATH}")


if __name__ == "__main__":
    main()
