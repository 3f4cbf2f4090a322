"""A run's restart point beside its results: OUT.ckpt.npz (the device state and the loop's
cursors) and OUT.ckpt.h5 (the results as they stood). `run --resume` continues from them."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np
from pydantic import ValidationError

from schemas.case import Case
from solver.errors import CaseError
from solver.run.output import ensure_space


class Checkpoints:
    def __init__(self, out: Path) -> None:
        self.out = out

    @property
    def path(self) -> Path:
        return self.out.with_suffix(".ckpt.npz")

    @property
    def results_copy(self) -> Path:
        return self.out.with_suffix(".ckpt.h5")

    def write(self, state: dict[str, np.ndarray], meta: dict[str, object]) -> None:
        """The full device state and the loop's cursors, written atomically, after a copy of
        the results file: HDF5 is not crash-safe, and a process killed inside an append can
        leave chunks of earlier steps unreadable (measured: 2 kills in 30 mid-write), so a
        resume starts from this copy. The copy goes first: a kill between the two leaves a
        copy newer than the state, which the resume cuts back to the state's step count."""
        ensure_space(self.out, self.out.stat().st_size + sum(a.nbytes for a in state.values()))
        _replace_atomically(self.out, self.results_copy)
        data = dict(state)
        data["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
        tmp = self.path.with_suffix(".tmp.npz")
        np.savez(tmp, **data)
        os.replace(tmp, self.path)

    def read(self) -> tuple[dict[str, np.ndarray], dict]:
        if not self.path.is_file():
            raise CaseError(f"--resume: no checkpoint at {self.path}")
        with np.load(self.path) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(data.pop("meta").tobytes().decode())
        return data, meta

    def check_same_run(self, case_json: str, precision: str) -> None:
        """A resume continues the run that wrote the checkpoint: the same case (as validated)
        and precision, or the appended steps would belong to another run; only time.end may
        differ (a run goes on past the end it had, as DualSPHysics' TimeMax raised on a
        restart). Checked before anything is touched, so a refused resume leaves the run as
        it was."""
        src = self.results_copy if self.results_copy.is_file() else self.out
        if not src.is_file():
            return  # restore_results says what is missing
        with h5py.File(src, "r") as f:
            case, prec = str(f.attrs.get("case", "")), str(f.attrs.get("precision", ""))
        if case != case_json and not _same_case_today(case, case_json):
            raise CaseError(
                f"--resume: {src} was written by a different case (its 'case' "
                "attribute differs from this one): resume with the case that "
                "started the run, or start afresh without --resume"
            )
        if prec != precision:
            raise CaseError(
                f"--resume: {src} was written in {prec} precision, not "
                f"{precision}: resume with --precision {prec}"
            )

    def restore_results(self) -> None:
        """Before a resume: the results file as the last checkpoint copied it, where a copy
        exists (checkpoints written before copies were kept resume from the file itself)."""
        if self.results_copy.is_file():
            _replace_atomically(self.results_copy, self.out)
        elif not self.out.is_file():
            raise CaseError(f"--resume: no results file at {self.out} to append to")

    def discard(self) -> None:
        """A fresh run replaces the results, so an older run's checkpoint goes too."""
        self.path.unlink(missing_ok=True)
        self.results_copy.unlink(missing_ok=True)

    def finished(self) -> None:
        """The results file was closed whole: the copy kept for a crash is not needed."""
        self.results_copy.unlink(missing_ok=True)


# What a run started from another run's checkpoint (run --start-from) may change: what it
# writes and when it ends. Everything else built the state the checkpoint holds, and the
# body_force probes' mks are in it too (their particles carry F_LOAD, solver/fluid/solver.py).
START_FROM_FREE = ("name", "description", "probes", "time.end", "time.output_interval")


def check_start_from(parent: Checkpoints, case: Case, precision: str) -> None:
    """A run started from `parent`'s checkpoint (as DualSPHysics' -partbegin) is the same
    scene in the same precision: only START_FROM_FREE may differ, and the body_force
    probes must sum the load on the same mks. Checked before anything is written."""
    flag = "--start-from"
    if not parent.path.is_file():
        raise CaseError(f"{flag}: no checkpoint at {parent.path}")
    src = parent.results_copy if parent.results_copy.is_file() else parent.out
    if not src.is_file():
        raise CaseError(f"{flag}: no results file beside {parent.path} to read its case from")
    with h5py.File(src, "r") as f:
        stored, prec = str(f.attrs.get("case", "")), str(f.attrs.get("precision", ""))
    try:
        old = Case.model_validate_json(stored)
    except ValidationError:
        raise CaseError(f"{flag}: {src} holds no case today's schema reads") from None
    a, b = (_dump_without(c, START_FROM_FREE) for c in (old, case))
    differ = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
    if differ:
        raise CaseError(
            f"{flag}: {src} was written by a case that differs in {', '.join(differ)}: a "
            f"run started from another's checkpoint may change only {', '.join(START_FROM_FREE)}"
        )
    mks = [sorted(p.mk for p in c.probes if p.kind == "body_force") for c in (old, case)]
    if mks[0] != mks[1]:
        raise CaseError(
            f"probes: body_force probes on mks {mks[1]}, and the run at {src} summed mks "
            f"{mks[0]}: {flag} keeps the mks (their particles are marked in the state)"
        )
    if prec != precision:
        raise CaseError(f"{flag}: {src} was written in {prec} precision, not {precision}")


def read_start_from(
    parent_out: Path, own: Checkpoints, case: Case, precision: str, end: float
) -> tuple[dict[str, np.ndarray], dict]:
    """The checkpoint of the run at parent_out, which a run of `case` into `own`'s output
    starts from, once it is known to be this scene's and to end before `end`."""
    parent = Checkpoints(parent_out)
    if parent.path.resolve() == own.path.resolve():
        raise CaseError(
            f"--start-from: {parent_out} is this run's own output: use --resume to continue it"
        )
    check_start_from(parent, case, precision)
    data, meta = parent.read()
    if meta["time"] >= end:
        raise CaseError(
            f"time.end: {end:g} s is not past the checkpoint's t = {meta['time']:.6g} s "
            f"in {parent.path}"
        )
    return data, meta


def _same_case_today(stored: str, case_json: str) -> bool:
    """The stored case, validated by today's schema, is this one but for time.end: a field
    the schema gained after the run started (with its default) does not make it another
    run. A run of hours spans sessions, and the code may grow between them (measured: the
    FSI2 record's 4 s predate `periodicity.x` and `boundary_conditions`)."""
    try:
        a, b = (
            _dump_without(Case.model_validate_json(c), ("time.end",)) for c in (stored, case_json)
        )
    except ValidationError:
        return False
    return a == b


def _dump_without(case: Case, keys: tuple[str, ...]) -> dict:
    """The case as JSON data without the named fields ("top" or "top.sub")."""
    d = case.model_dump(mode="json")
    for key in keys:
        top, _, sub = key.partition(".")
        if sub:
            d[top].pop(sub)
        else:
            d.pop(top)
    return d


def _replace_atomically(src: Path, dst: Path) -> None:
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def segments_so_far(meta: dict[str, object]) -> list[dict[str, object]]:
    """The segments a checkpoint's state took to reach it. A checkpoint written before
    segments were kept names only where it stands; that stretch's wall time is unknown."""
    if "segments" in meta:
        return list(meta["segments"])  # type: ignore[arg-type]
    return [
        {
            "device": None,
            "precision": None,
            "started": None,
            "from_time": 0.0,
            "from_step": 0,
            "to_time": meta["time"],
            "to_step": meta["step"],
            "wall_s": None,
        }
    ]
