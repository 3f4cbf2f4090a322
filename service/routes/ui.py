"""The browser page (GET /ui): plain HTML and JS in service/ui/, and plotly.js from the plotly
package, all served here (no CDN). The page itself needs no token; the API calls it makes
send the one it asks the user for."""

from __future__ import annotations

from importlib import resources

from fastapi import FastAPI
from fastapi.responses import FileResponse, RedirectResponse

ASSETS = {"app.js": "text/javascript", "app.css": "text/css", "index.html": "text/html"}


def add_ui_routes(app: FastAPI) -> None:
    ui = resources.files("service") / "ui"
    plotly_js = resources.files("plotly") / "package_data" / "plotly.min.js"

    @app.get("/", include_in_schema=False)
    async def root() -> RedirectResponse:
        return RedirectResponse("/ui")

    @app.get("/ui", include_in_schema=False)
    async def page() -> FileResponse:
        return FileResponse(str(ui / "index.html"), media_type="text/html")

    @app.get("/ui/plotly.min.js", include_in_schema=False)
    async def plotly() -> FileResponse:
        return FileResponse(str(plotly_js), media_type="text/javascript")

    @app.get("/ui/{name}", include_in_schema=False)
    async def asset(name: str) -> FileResponse:
        from service.errors import ApiError

        if name not in ASSETS:
            raise ApiError(404, "no such asset", f"the page's assets: {sorted(ASSETS)}")
        return FileResponse(str(ui / name), media_type=ASSETS[name])
