"""`python -m service.client` (or `flexsph-client`): the service from a terminal.

    flexsph-client submit case.json --wait     submit, follow, print the job as it ended
    flexsph-client list [--state running]
    flexsph-client watch JOB                   a progress bar until the job ends
    flexsph-client probes JOB NAME [--csv]     one probe's series (JSON, or CSV)
    flexsph-client fetch JOB -o out.h5         the results file (resumes a partial one)
    flexsph-client cancel JOB

--url and --token, or FLEXSPH_URL and FLEXSPH_TOKEN. Exit codes as the solver's CLI: 0 done,
2 a case or request the service refused (the fields it names are printed), 1 a job that
failed or was cancelled, or a service that could not be reached.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import httpx

from service.client import Client, ServiceError


def _bar(job_or_progress: dict[str, Any], width: int = 30) -> str:
    p = job_or_progress.get("progress", job_or_progress)
    f = float(p.get("fraction") or 0.0)
    eta = p.get("eta_s")
    tail = f"  ETA {eta:.0f} s" if isinstance(eta, (int, float)) else ""
    done = int(round(f * width))
    t = p.get("sim_time", 0)
    return f"[{'#' * done}{'.' * (width - done)}] {100 * f:5.1f}%  t={t:.4g} s{tail}"


def _follow(c: Client, job_id: str, quiet: bool) -> dict[str, Any]:
    tty = sys.stderr.isatty()

    def show(typ: str, data: dict[str, Any]) -> None:
        if quiet:
            return
        if typ == "progress":
            line = _bar(data)
            sys.stderr.write(f"\r{line}" if tty else f"{line}\n")
        elif typ == "state":
            sys.stderr.write(("\n" if tty else "") + f"state: {data.get('state')}\n")
        sys.stderr.flush()

    return c.wait(job_id, show)


def _print(obj: object) -> None:
    print(json.dumps(obj, indent=2))


def _case(path: str) -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise SystemExit(f"error: {path}: no such file")
    try:
        return json.loads(p.read_text())
    except (ValueError, UnicodeDecodeError) as exc:
        raise SystemExit(f"error: {path}: not JSON ({exc})") from None


def run(a: argparse.Namespace) -> int:
    with Client(a.url, a.token) as c:
        if a.cmd == "submit":
            job = c.submit(_case(a.case), a.device_kind)
            print(job["id"])
            if not a.wait:
                return 0
            end = _follow(c, job["id"], a.quiet)
            _print(end)
            return 0 if end["state"] == "succeeded" else 1
        if a.cmd == "list":
            for j in c.jobs(a.state):
                pct = 100 * j["progress"]["fraction"]
                print(f"{j['id']}  {j['state']:<10} {pct:5.1f}%  {j['name']}")
            return 0
        if a.cmd == "watch":
            end = _follow(c, a.job, False)
            return 0 if end["state"] == "succeeded" else 1
        if a.cmd == "probes":
            if a.csv:
                sys.stdout.write(c.probe_csv(a.job, a.name))
            else:
                _print(c.probe(a.job, a.name))
            return 0
        if a.cmd == "fetch":
            size = c.fetch(a.job, Path(a.output))
            print(f"{a.output}: {size} bytes", file=sys.stderr)
            return 0
        if a.cmd == "cancel":
            _print(c.cancel(a.job))
            return 0
    return 2


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="flexsph-client", description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="service URL (default: FLEXSPH_URL, else http://127.0.0.1:8000)")
    ap.add_argument("--token", help="bearer token (default: FLEXSPH_TOKEN)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("submit", help="submit a case JSON file")
    s.add_argument("case")
    s.add_argument("--wait", action="store_true", help="follow it to its end")
    s.add_argument("--quiet", action="store_true", help="with --wait: no progress lines")
    s.add_argument("--device-kind", default="any", choices=["any", "cpu", "gpu"])
    s = sub.add_parser("list", help="list jobs")
    s.add_argument("--state", choices=["queued", "running", "succeeded", "failed", "cancelled"])
    s = sub.add_parser("watch", help="a progress bar until the job ends")
    s.add_argument("job")
    s = sub.add_parser("probes", help="one probe's series")
    s.add_argument("job")
    s.add_argument("name")
    s.add_argument("--csv", action="store_true", help="CSV instead of JSON")
    s = sub.add_parser("fetch", help="download the results file (resumable)")
    s.add_argument("job")
    s.add_argument("-o", "--output", required=True)
    s = sub.add_parser("cancel", help="cancel a queued or running job")
    s.add_argument("job")
    return ap


def main(argv: list[str] | None = None) -> int:
    a = parser().parse_args(argv)
    try:
        return run(a)
    except ServiceError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2 if exc.invalid_input else 1
    except httpx.TransportError as exc:
        print(
            f"error: cannot reach the service at {a.url or 'FLEXSPH_URL'}: {exc}", file=sys.stderr
        )
        return 1
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
