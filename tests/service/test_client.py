"""The Python client and its command line (service/client.py, service/client_cli.py) against a
running service with a token: submit, watch, probes, fetch (interrupted and resumed gives the
same bytes), cancel, a sweep of three variants, and the exit codes."""

from __future__ import annotations

import json

import h5py
import pytest

from service.client import Client, ServiceError
from service.client_cli import main

from .service_util import running, small_dambreak

TOKEN = "client-test-token"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with running(tmp_path_factory.mktemp("cli") / "data", FLEXSPH_TOKEN=TOKEN) as s:
        yield s


@pytest.fixture
def client(server):
    with Client(server.url, TOKEN) as c:
        yield c


def test_submit_wait_probe_and_fetch(client, tmp_path) -> None:
    job = client.submit(small_dambreak(end=0.1))
    seen: list[str] = []
    end = client.wait(job["id"], lambda typ, data: seen.append(typ))
    assert end["state"] == "succeeded" and end["progress"]["fraction"] == 1.0
    assert "state" in seen
    names = [p["name"] for p in client.probes(job["id"])]
    assert names
    series = client.probe(job["id"], names[0])
    assert len(series["time"]) > 5
    whole = tmp_path / "whole.h5"
    size = client.fetch(job["id"], whole)
    assert size == whole.stat().st_size > 0
    # a download cut part-way resumes with Range and ends with the same bytes
    part = tmp_path / "part.h5"
    part.write_bytes(whole.read_bytes()[: size // 3])
    assert client.fetch(job["id"], part) == size
    assert part.read_bytes() == whole.read_bytes()
    with h5py.File(part) as f:
        assert "VTKHDF" in f


def test_sweep_of_three_variants(client) -> None:
    ids = [client.submit(small_dambreak(end=0.05, name=f"sweep{k}"))["id"] for k in range(3)]
    ends = [client.wait(i) for i in ids]
    assert [e["state"] for e in ends] == ["succeeded"] * 3
    series = [client.probe(i, client.probes(i)[0]["name"]) for i in ids]
    assert all(len(s["time"]) > 2 for s in series)
    listed = {j["id"] for j in client.jobs()}
    assert set(ids) <= listed


def test_refusals_name_the_field(client) -> None:
    bad = small_dambreak()
    bad["dp"] = -1
    with pytest.raises(ServiceError) as e:
        client.submit(bad)
    assert e.value.status == 422 and any(f.startswith("dp") for f in e.value.fields)
    with pytest.raises(ServiceError) as e:
        client.job("no-such-job")
    assert e.value.status == 404


def test_cli(server, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("FLEXSPH_URL", server.url)
    monkeypatch.setenv("FLEXSPH_TOKEN", TOKEN)
    case = tmp_path / "case.json"
    case.write_text(json.dumps(small_dambreak(end=0.05, name="cli")))
    assert main(["submit", str(case), "--wait", "--quiet"]) == 0
    out = capsys.readouterr().out
    job_id = out.split("\n", 1)[0].strip()
    assert json.loads(out.split("\n", 1)[1])["state"] == "succeeded"
    assert main(["list"]) == 0 and job_id in capsys.readouterr().out
    assert main(["watch", job_id]) == 0
    name = Client(server.url, TOKEN).probes(job_id)[0]["name"]
    assert main(["probes", job_id, name, "--csv"]) == 0
    assert capsys.readouterr().out.startswith("time")
    assert main(["fetch", job_id, "-o", str(tmp_path / "r.h5")]) == 0
    assert (tmp_path / "r.h5").stat().st_size > 0
    # a job that has ended cannot be cancelled: the service refuses (409), exit 2
    assert main(["cancel", job_id]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**small_dambreak(), "dp": 0}))
    assert main(["submit", str(bad)]) == 2
    assert "dp" in capsys.readouterr().err
    assert main(["--url", "http://127.0.0.1:9", "list"]) == 1
    assert main(["--token", "wrong", "list"]) == 2
