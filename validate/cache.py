"""One cache of finished runs for the studies: a JSON row per label in a folder, reused
unless the study is asked to run afresh."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any


class RunCache:
    def __init__(
        self, folder: Path, fresh: bool = False, prefix: str = "", sanitise: bool = False
    ) -> None:
        """prefix and sanitise (every character but letters and digits to '_') name the
        files as the study that reads them always has."""
        self.folder, self.fresh, self.prefix, self.sanitise = folder, fresh, prefix, sanitise

    def path(self, label: str) -> Path:
        name = re.sub(r"[^A-Za-z0-9]", "_", label) if self.sanitise else label
        return self.folder / f"{self.prefix}{name}.json"

    def get(self, label: str) -> dict[str, Any] | None:
        p = self.path(label)
        if self.fresh or not p.is_file():
            return None
        return json.loads(p.read_text())

    def put(self, label: str, row: dict[str, Any], indent: int | None = None) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path(label).write_text(json.dumps(row, indent=indent, default=str))
