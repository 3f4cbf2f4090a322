"""Write the service's OpenAPI document from the app (`python -m service.openapi`):
service/openapi.json, the contract clients are held to (tests/schemas/test_schema.py checks it is
current)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from service.app import create_app
from service.settings import Settings

OPENAPI_PATH = Path(__file__).with_name("openapi.json")


def openapi_text() -> str:
    with tempfile.TemporaryDirectory() as tmp:
        app = create_app(Settings(data_dir=Path(tmp), embedded_worker=False))
        return json.dumps(app.openapi(), indent=2, sort_keys=True) + "\n"


def main() -> None:
    OPENAPI_PATH.write_text(openapi_text())
    print(f"wrote {OPENAPI_PATH}")


if __name__ == "__main__":
    main()
