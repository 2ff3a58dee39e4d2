"""Verification campaigns on Dask distributed: the time-domain cross-check of ``spanwind
verify`` for many cases, speeds and seeds, on a cluster the user already has.

A campaign (:class:`Campaign`, from Python or a TOML file) expands into independent tasks:

* ``records``: one case x one speed x one block of seeds -- the seeded buffeting records of
  check (a) (synthesised turbulence, Roger's self-excited forces, exact integration);
* ``flutter``: one case -- the free decays of check (b);
* ``vortex``: one case -- the vortex lock-in records of check (c), where the case has vortex data.

Tasks run on a ``dask.distributed.Client`` (a ``LocalCluster`` of processes by default). Each
finished task is written at once to the campaign's store, one Parquet file per task (written
under a temporary name and renamed), so an interrupted campaign resumes where it stopped and
nothing finished is computed again. The merged report of every case is assembled exactly as
the serial run assembles it (records taken in the plan's seed order), so it is byte for byte the
``verify.md`` / ``verify.json`` of ``spanwind verify`` with the same seeds, whatever the number of
workers or the order in which tasks finish. Seeds belong to tasks, never to workers.

A worker that dies costs only its running tasks (Dask reschedules them); a task that raises is
reported with its case, speed and seeds and does not stop the others; a case that does not
validate is rejected before anything is submitted.
"""

from __future__ import annotations

import json
import os
import re
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

from . import _spanwind as _core
from . import SpanwindError, VerifyResult, _scalar, _speeds

__all__ = ["CaseSpec", "Campaign", "CampaignResult", "TaskFailure", "run_task"]

_CHECKS = ("buffeting", "flutter", "vortex")


@dataclass
class CaseSpec:
    """One case of a campaign: its TOML file, the speeds of the buffeting check (m/s) and,
    optionally, the speeds of the vortex check."""

    file: str
    speeds_m_s: Sequence[float] = ()
    vortex_speeds_m_s: Optional[Sequence[float]] = None
    name: Optional[str] = None


@dataclass
class TaskFailure:
    """A task that raised: what it was (case, speed, seeds) and the error."""

    task_id: str
    case: str
    kind: str
    speed_m_s: Optional[float]
    seeds: List[int]
    error: str

    def __str__(self) -> str:
        where = f"case {self.case}, {self.kind}"
        if self.speed_m_s is not None:
            where += f", {self.speed_m_s} m/s"
        if self.seeds:
            where += f", seeds {self.seeds}"
        return f"{where}: {self.error}"


@dataclass
class Campaign:
    """A verification campaign: cases x speeds x seeds, record length and checks.

    Parameters
    ----------
    cases : list of CaseSpec (or dicts with its fields)
    seeds : the seeds of every speed (``spanwind verify --seeds N`` is ``range(1, N + 1)``)
    record_s, dt_s : record length after the start-up, and time step, s
    checks : any of "buffeting", "flutter", "vortex"
    vortex_record_s : vortex record length after the warm-up, s
    seeds_per_task : seeds in one ``records`` task (a task should take seconds to minutes)
    name : the campaign's name (in messages and the store's description)
    resolve : instead of ``seeds``, the resolution every judged buffeting line must reach
        (relative, 0.02 = 2 %): each case's seeds and record length are sized for it as
        ``spanwind verify --resolve`` sizes them, before anything is submitted
    max_minutes : with ``resolve``, refuse a case whose records are estimated to take longer
    """

    cases: List[CaseSpec]
    seeds: Sequence[int] = tuple(range(1, 9))
    record_s: float = 600.0
    dt_s: float = 0.1
    checks: Sequence[str] = _CHECKS
    vortex_record_s: float = 3600.0
    seeds_per_task: int = 2
    name: str = "campaign"
    resolve: Optional[float] = None
    max_minutes: float = 120.0
    _plans: Dict[int, str] = field(default_factory=dict, repr=False)
    _sized: Dict[int, str] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.cases = [c if isinstance(c, CaseSpec) else CaseSpec(**c) for c in self.cases]

    # -- description -------------------------------------------------------------------------
    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Campaign":
        """A campaign from a TOML file: top-level keys ``name``, ``seeds`` (a count N for
        1..N, or a list), ``record_s``, ``dt_s``, ``checks``, ``vortex_record_s``,
        ``seeds_per_task`` and one ``[[cases]]`` table per case with ``file`` (relative to the
        campaign file), ``speeds_m_s`` and optionally ``vortex_speeds_m_s``, ``name``."""
        path = os.fspath(path)
        try:
            import tomllib  # Python 3.11+
        except ImportError:  # pragma: no cover
            import tomli as tomllib  # type: ignore
        try:
            with open(path, "rb") as f:
                doc = tomllib.load(f)
        except OSError as e:
            raise SpanwindError(f"{path}: cannot be read ({e}); expected a campaign file") from e
        except tomllib.TOMLDecodeError as e:
            raise SpanwindError(f"{path}: {e}; expected a TOML campaign file") from e
        known = {"name", "seeds", "record_s", "dt_s", "checks", "vortex_record_s",
                 "seeds_per_task", "cases", "resolve", "max_minutes"}
        for k in doc:
            if k not in known:
                raise SpanwindError(f"{path}: {k}: unknown key; expected one of {sorted(known)}")
        base = os.path.dirname(os.path.abspath(path))
        cases = []
        raw_cases = doc.get("cases", [])
        if not isinstance(raw_cases, list):
            raise SpanwindError(f"{path}: cases: a {type(raw_cases).__name__}; expected [[cases]] tables")
        for i, c in enumerate(raw_cases):
            if not isinstance(c, dict):
                raise SpanwindError(f"{path}: cases[{i}]: a {type(c).__name__}; expected a [[cases]] table")
            unknown = set(c) - {"file", "speeds_m_s", "vortex_speeds_m_s", "name"}
            if unknown:
                raise SpanwindError(f"{path}: cases[{i}]: unknown keys {sorted(unknown)}; expected file, speeds_m_s, vortex_speeds_m_s, name")
            if "file" not in c:
                raise SpanwindError(f"{path}: cases[{i}].file: missing; expected the case's TOML file")
            c = dict(c)
            c["file"] = os.path.join(base, c["file"])
            cases.append(CaseSpec(**c))
        seeds = doc.get("seeds", 8)
        kw: Dict[str, Any] = {k: doc[k] for k in ("record_s", "dt_s", "checks",
                                                   "vortex_record_s", "seeds_per_task", "name",
                                                   "resolve", "max_minutes")
                              if k in doc}
        if isinstance(seeds, bool) or not isinstance(seeds, (int, list)):
            raise SpanwindError(f"{path}: seeds: {seeds!r}; expected a count N (seeds 1..N) or a list of seeds")
        seeds = list(range(1, seeds + 1)) if isinstance(seeds, int) else list(seeds)
        kw.setdefault("name", path)
        return cls(cases=cases, seeds=seeds, **kw)

    def _validate(self) -> List[Any]:
        """Loads every case and checks every argument; nothing is submitted before this
        passes. Returns the case handles."""
        if not self.cases:
            raise SpanwindError(f"{self.name}: cases: empty; expected at least one case")
        bad = [c for c in self.checks if c not in _CHECKS]
        if bad:
            raise SpanwindError(f"{self.name}: checks: {bad}; expected any of {list(_CHECKS)}")
        if self.resolve is not None and not (
            isinstance(self.resolve, (int, float)) and not isinstance(self.resolve, bool)
            and 1e-4 <= self.resolve <= 1.0
        ):
            raise SpanwindError(
                f"{self.name}: resolve: {self.resolve!r}; expected a relative resolution from "
                "1e-4 to 1 (0.02 = 2 %)"
            )
        if not (isinstance(self.seeds_per_task, int) and self.seeds_per_task >= 1):
            raise SpanwindError(
                f"{self.name}: seeds_per_task: {self.seeds_per_task!r}; expected a whole number >= 1"
            )
        handles = []
        for i, c in enumerate(self.cases):
            h = _core.load_case(os.path.abspath(c.file))
            where = f"{c.file}: " if c.file else f"{self.name}: cases[{i}]."
            speeds = _speeds(c.speeds_m_s, f"{where}speeds_m_s") if "buffeting" in self.checks else []
            if "buffeting" in self.checks and not speeds:
                raise SpanwindError(
                    f"{c.file}: speeds_m_s: empty; expected the speeds of the buffeting check "
                    "(or leave 'buffeting' out of checks)"
                )
            self._plans[i] = h.verify_plan(
                speeds,
                "flutter" in self.checks,
                "vortex" in self.checks,
                None if c.vortex_speeds_m_s is None else _speeds(c.vortex_speeds_m_s, f"{where}vortex_speeds_m_s"),
                [_scalar(s, f"{self.name}: seeds[{k}]", "a whole-number seed ≥ 0", integer=True)
                 for k, s in enumerate(self.seeds)],
                _scalar(self.record_s, f"{self.name}: record_s", "a record length in s"),
                _scalar(self.dt_s, f"{self.name}: dt_s", "a time step in s"),
                _scalar(self.vortex_record_s, f"{self.name}: vortex_record_s", "a record length in s"),
            )
            # Sized once per campaign object (the sizing runs the frequency domain and short
            # calibration records); the sized plan is deterministic, so a resumed run matches.
            if self.resolve is not None and speeds:
                if i not in self._sized:
                    self._sized[i] = h.sized_plan(
                        self._plans[i], float(self.resolve),
                        _scalar(self.max_minutes, f"{self.name}: max_minutes", "a time limit in minutes"))
                self._plans[i] = self._sized[i]
            handles.append(h)
        return handles

    def tasks(self) -> List[Dict[str, Any]]:
        """The campaign's independent tasks (validating every case first)."""
        self._validate()
        out = []
        for i, c in enumerate(self.cases):
            file = os.path.abspath(c.file)
            plan = self._plans[i]
            # The plan's seeds: the campaign's, or those its resolution chose for this case.
            seeds = [int(s) for s in json.loads(plan)["seeds"]]
            blocks = [seeds[k : k + self.seeds_per_task]
                      for k in range(0, len(seeds), self.seeds_per_task)]
            base = {"case_index": i, "file": file, "plan": plan}
            if "buffeting" in self.checks:
                for u in c.speeds_m_s:
                    for b in blocks:
                        out.append(dict(base, kind="records", speed_m_s=float(u), seeds=b,
                                        id=_task_id(i, "records", float(u), b)))
            if "flutter" in self.checks:
                out.append(dict(base, kind="flutter", speed_m_s=None, seeds=[],
                                id=_task_id(i, "flutter", None, [])))
            if "vortex" in self.checks:
                out.append(dict(base, kind="vortex", speed_m_s=None, seeds=[],
                                id=_task_id(i, "vortex", None, [])))
        return out

    def describe(self) -> Dict[str, Any]:
        """What identifies the campaign in its store (a resumed run must match it)."""
        self._validate()
        return {
            "name": self.name,
            "cases": [
                {"file": os.path.abspath(c.file), "plan": json.loads(self._plans[i])}
                for i, c in enumerate(self.cases)
            ],
            "seeds_per_task": self.seeds_per_task,
        }

    # -- running -----------------------------------------------------------------------------
    def run(
        self,
        store: Union[str, os.PathLike],
        *,
        client: Any = None,
        n_workers: int = 2,
        progress: Union[None, bool, Callable[[int, int], Any]] = True,
        reports: bool = True,
    ) -> "CampaignResult":
        """Runs every task not yet in ``store`` on ``client`` (a LocalCluster of ``n_workers``
        processes when None), writing each finished task to ``store/tasks/`` as it arrives,
        then merges the results (:class:`CampaignResult`) and, with ``reports``, writes each
        case's verify.md, verify.json and charts to ``store/reports/<case>/``."""
        store = os.fspath(store)
        tasks = self.tasks()  # validates every case before anything is submitted
        desc = self.describe()
        os.makedirs(os.path.join(store, "tasks"), exist_ok=True)
        dpath = os.path.join(store, "campaign.json")
        if os.path.exists(dpath):
            with open(dpath) as f:
                old = json.load(f)
            if old != json.loads(json.dumps(desc)):
                raise SpanwindError(
                    f"{dpath}: the store holds another campaign (cases, plans or task size "
                    "differ); expected the same campaign to resume, or a new store"
                )
        else:
            _write_atomic(dpath, json.dumps(desc, indent=1).encode())
        done_ids = {n[:-8] for n in os.listdir(os.path.join(store, "tasks")) if n.endswith(".parquet")}
        todo = [t for t in tasks if t["id"] not in done_ids]
        failures: List[TaskFailure] = []
        computed: List[str] = []
        own_cluster = None
        if todo:
            from dask.distributed import Client, LocalCluster, as_completed

            if client is None:
                own_cluster = LocalCluster(
                    n_workers=n_workers, threads_per_worker=1, processes=True,
                    dashboard_address=":0",
                )
                client = Client(own_cluster)
            try:
                link = getattr(client, "dashboard_link", None)
                if link and progress:
                    print(f"spanwind campaign {self.name}: {len(todo)} of {len(tasks)} tasks to run; dashboard {link}", file=sys.stderr)
                cb = _progress_cb(progress, len(todo))
                futures = [
                    client.submit(run_task, t, key=f"spanwind-{t['id']}", pure=False)
                    for t in todo
                ]
                by_key = {f.key: t for f, t in zip(futures, todo)}
                n = 0
                for fut in as_completed(futures):
                    t = by_key[fut.key]
                    if fut.status == "error":
                        exc = fut.exception()
                        failures.append(TaskFailure(t["id"], t["file"], t["kind"],
                                                    t["speed_m_s"], list(t["seeds"]), str(exc)))
                    else:
                        _write_task(store, t, fut.result())
                        computed.append(t["id"])
                    fut.release()
                    n += 1
                    if cb:
                        cb(n, len(todo))
            finally:
                if own_cluster is not None:
                    client.close()
                    own_cluster.close()
        result = CampaignResult.from_store(store, self, failures=failures, computed=computed)
        if reports:
            result.write_reports(os.path.join(store, "reports"))
        return result


def _task_id(i: int, kind: str, speed: Optional[float], seeds: Sequence[int]) -> str:
    s = f"case{i:03d}-{kind}"
    if speed is not None:
        s += f"-u{speed!r}"
    if seeds:
        s += "-s" + "_".join(str(x) for x in seeds)
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", s)


def _progress_cb(progress: Any, total: int):
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    try:
        from tqdm.auto import tqdm  # type: ignore

        bar = tqdm(total=total, desc="tasks")

        def cb(n: int, _total: int) -> None:
            bar.n = n
            bar.refresh()
            if n >= _total:
                bar.close()

        return cb
    except ImportError:
        start = time.time()

        def cb(n: int, _total: int) -> None:
            print(f"\rtasks {n}/{_total} ({time.time() - start:.0f} s)", end="" if n < _total else "\n",
                  file=sys.stderr, flush=True)

        return cb


# -- the unit of work (runs on a worker) -------------------------------------------------------

_SETUPS: Dict[Any, Any] = {}


def run_task(task: Dict[str, Any]) -> List[str]:
    """Runs one task (on a worker): the JSON of its records, or of its flutter or vortex
    check. The case and the shared setup (rational fits) are kept per worker process."""
    try:
        key = (task["file"], task["plan"])
        h = _SETUPS.get(key)
        if h is None:
            h = _core.load_case(task["file"]).verify_setup(task["plan"])
            _SETUPS[key] = h
        if task["kind"] == "records":
            return list(h.records(float(task["speed_m_s"]), [int(s) for s in task["seeds"]]))
        if task["kind"] == "flutter":
            return [h.flutter()]
        if task["kind"] == "vortex":
            return [h.vortex()]
        raise SpanwindError(f"kind: {task['kind']!r}; expected records, flutter or vortex")
    except Exception as e:
        where = f"case {task['file']}, {task['kind']}"
        if task.get("speed_m_s") is not None:
            where += f", {task['speed_m_s']} m/s"
        if task.get("seeds"):
            where += f", seeds {list(task['seeds'])}"
        raise RuntimeError(f"{where}: {e}") from e


# -- the store ---------------------------------------------------------------------------------


def _write_atomic(path: str, data: bytes) -> None:
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _write_task(store: str, t: Dict[str, Any], payload: List[str]) -> None:
    """One task's rows (one per record, or one for a flutter or vortex check) as Parquet:
    task_id, kind, case, speed_m_s, seed, ok, rms and peak_factor (per output DOF) and the exact
    JSON payload the merge reads."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = []
    for p in payload:
        d = json.loads(p) if t["kind"] == "records" else None
        rows.append({
            "task_id": t["id"],
            "kind": t["kind"],
            "case_index": t["case_index"],
            "case": t["file"],
            "speed_m_s": t["speed_m_s"],
            "seed": None if d is None else d["seed"],
            "ok": None if d is None else d["ok"],
            "rms": None if d is None else d["rms"],
            "peak_factor": None if d is None else d["peak_factor"],
            "payload": p,
        })
    schema = pa.schema([
        ("task_id", pa.string()), ("kind", pa.string()), ("case_index", pa.int64()),
        ("case", pa.string()), ("speed_m_s", pa.float64()), ("seed", pa.int64()),
        ("ok", pa.bool_()), ("rms", pa.list_(pa.float64())),
        ("peak_factor", pa.list_(pa.float64())), ("payload", pa.string()),
    ])
    table = pa.Table.from_pylist(rows, schema=schema)
    path = os.path.join(store, "tasks", f"{t['id']}.parquet")
    tmp = path + ".tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, path)


class CampaignResult:
    """The merged result of a campaign: per case the :class:`~spanwind.VerifyResult` assembled
    from the store (the serial run's report), the task failures and which tasks this run
    computed (the others came from the store)."""

    def __init__(self, campaign: Campaign, verifications: Dict[int, VerifyResult],
                 failures: List[TaskFailure], computed: List[str], missing: List[str]):
        self.campaign = campaign
        self.verifications = verifications
        self.failures = failures
        self.computed = computed
        #: Tasks without a result (failed in this run or never run): their cases have no
        #: merged report.
        self.missing = missing

    @property
    def passed(self) -> bool:
        return not self.missing and all(v.passed for v in self.verifications.values())

    @classmethod
    def from_store(cls, store: str, campaign: Campaign, failures: Sequence[TaskFailure] = (),
                   computed: Sequence[str] = ()) -> "CampaignResult":
        import pyarrow.parquet as pq

        tasks = campaign.tasks()
        tdir = os.path.join(store, "tasks")
        have = {}
        for t in tasks:
            p = os.path.join(tdir, f"{t['id']}.parquet")
            if os.path.exists(p):
                have[t["id"]] = pq.read_table(p).to_pylist()
        missing = [t["id"] for t in tasks if t["id"] not in have]
        verifications: Dict[int, VerifyResult] = {}
        for i, c in enumerate(campaign.cases):
            mine = [t for t in tasks if t["case_index"] == i]
            if any(t["id"] not in have for t in mine):
                continue
            records = [r["payload"] for t in mine if t["kind"] == "records" for r in have[t["id"]]]
            fl = [have[t["id"]][0]["payload"] for t in mine if t["kind"] == "flutter"]
            vx = [have[t["id"]][0]["payload"] for t in mine if t["kind"] == "vortex"]
            setup = _core.load_case(os.path.abspath(c.file)).verify_setup(campaign._plans[i])
            # A check not asked for is immediate (and the serial run's "not asked for").
            flutter = fl[0] if fl else setup.flutter()
            vortex = vx[0] if vx else setup.vortex()
            verifications[i] = VerifyResult(setup.assemble(records, flutter, vortex))
        return cls(campaign, verifications, list(failures), list(computed), missing)

    def write_reports(self, folder: Union[str, os.PathLike]) -> None:
        """verify.md, verify.json and the charts of every merged case, in ``folder/<case>``."""
        folder = os.fspath(folder)
        for i, v in self.verifications.items():
            c = self.campaign.cases[i]
            name = c.name or f"{i:03d}-{os.path.splitext(os.path.basename(c.file))[0]}"
            v.write(os.path.join(folder, name))

    def records_table(self, store: Union[str, os.PathLike]):
        """Every record's row of the store as one pyarrow Table (the columnar result set)."""
        import pyarrow.dataset as ds

        tdir = os.path.join(os.fspath(store), "tasks")
        files = sorted(os.path.join(tdir, n) for n in os.listdir(tdir) if n.endswith(".parquet"))
        return ds.dataset(files, format="parquet").to_table()

    def __repr__(self) -> str:
        return (f"<CampaignResult {self.campaign.name!r}: {len(self.verifications)} of "
                f"{len(self.campaign.cases)} cases merged, {len(self.failures)} failures, "
                f"{len(self.computed)} tasks computed now>")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m spanwind.campaign CAMPAIGN.toml --store DIR [--scheduler ADDRESS]
    [--workers N]``: runs (or resumes) a campaign; exit 0 when every merged check passes, 1 when
    one fails or a task failed, 2 on bad input."""
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m spanwind.campaign",
        description="Run or resume a spanwind verification campaign on Dask distributed: a "
        "LocalCluster of --workers processes, or the scheduler at --scheduler "
        "(tcp://host:8786). Results go to STORE/tasks (Parquet, one file per task) and "
        "STORE/reports/<case>/verify.md.",
    )
    p.add_argument("campaign", help="the campaign file (TOML)")
    p.add_argument("--store", required=True, help="the campaign's folder (created; resumed if it exists)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    a = p.parse_args(argv)
    try:
        camp = Campaign.load(a.campaign)
        client = None
        if a.scheduler:
            from dask.distributed import Client

            client = Client(a.scheduler)
        r = camp.run(a.store, client=client, n_workers=a.workers, progress=True)
    except SpanwindError as e:
        print(e, file=sys.stderr)
        return 2
    for f in r.failures:
        print(f"task failed: {f}", file=sys.stderr)
    for i, v in sorted(r.verifications.items()):
        print(f"{camp.cases[i].name or camp.cases[i].file}: {'pass' if v.passed else 'FAIL'}")
    print(f"{len(r.computed)} tasks computed, {len(r.missing)} without a result; reports in "
          f"{os.path.join(os.fspath(a.store), 'reports')}")
    return 0 if r.passed else 1


if __name__ == "__main__":
    sys.exit(main())
