"""`python -m service`: the API on FLEXSPH_HOST:FLEXSPH_PORT with an embedded worker."""

from __future__ import annotations

import logging

import uvicorn

from service.app import create_app
from service.settings import Settings


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s service %(message)s")
    settings = Settings()
    settings.check_exposure()
    uvicorn.run(
        create_app(settings),
        host=settings.host,
        port=settings.port,
        log_level="warning",
        # open requests and event streams get a quarter of the grace (Settings)
        timeout_graceful_shutdown=max(1, round(settings.shutdown_grace_s / 4)),
    )


if __name__ == "__main__":
    main()
