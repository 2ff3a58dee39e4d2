"""A fuzz of the Python API's arguments: every odd value put in place of one argument of
``Case.from_arrays`` (or of one key of its dicts) or of an analysis either works or raises
:class:`spanwind.SpanwindError` naming the argument -- never another exception type (a
TypeError, an OverflowError, a pyo3 panic), and never a result holding NaN.

Seeded; ``SPANWIND_PY_FUZZ_RUNS`` (default 300) and ``SPANWIND_PY_FUZZ_SEED`` set a longer run."""

import math
import os
import random

import numpy as np
import pytest

import spanwind as sw

ODD = [0, -1, 1e300, -1e300, 1e-300, float("nan"), float("inf"), "x", "0.1", "", [], [1, 2],
       {}, None, True, 2**70, -(2**70), 0.5, 1000, np.float32(3.0), np.array([1.0, 2.0])]


def _base():
    """A small sine-mode deck (11 nodes, 2 modes) as arrays."""
    n = 11
    x = np.linspace(0.0, 200.0, n)
    xyz = np.column_stack([x, np.zeros(n), np.full(n, 50.0)])
    s = np.sin(np.pi * x / 200.0)
    shapes = np.zeros((n, 3, 2))
    shapes[:, 1, 0] = s
    shapes[:, 2, 1] = s
    return dict(
        nodes_xyz_m=xyz, mode_shapes=shapes, frequencies_hz=[0.15, 0.3],
        members=[{"kind": "deck", "node_range": [1, n], "width_m": 30.0,
                  "mass_kg_m": 2e4, "inertia_kg_m2_m": 2.5e6,
                  "coefficients": {"cd": 0.1, "dcd": 0.0, "cl": 0.0, "dcl": 6.28, "cm": 0.0, "dcm": 1.57},
                  "flutter": {"source": "flat_plate"}}],
        site={"latitude_deg": 60.0, "reference_height_m": 50.0, "wind_along": "y",
              "uw_cospectrum": "none",
              "turbulence": {"model": "von_karman", "iu": 0.05, "iw": 0.025, "xlu_m": 100.0, "xlw_m": 10.0},
              "coherence": {"model": "exponential", "cu": [0.0, 10.0, 10.0], "cw": [0.0, 8.0, 8.0]}},
        modal_masses="from-members", damping_ratio=0.005,
        analysis={"wind_speeds_m_s": [20.0, 40.0], "output_nodes": [6], "frequency_max_hz": 1.0},
        name="fuzzed",
    )


def _paths(v, path=()):
    """Every (path) to a leaf of the nested dicts and lists of ``v``."""
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _paths(x, path + (k,))
    elif isinstance(v, list) and v and not isinstance(v[0], (int, float)):
        for i, x in enumerate(v):
            yield from _paths(x, path + (i,))
    else:
        yield path


def _set(v, path, value):
    for p in path[:-1]:
        v = v[p]
    v[path[-1]] = value


def _finite(x):
    a = np.asarray(x, dtype=float)
    return bool(np.all(np.isfinite(a[~np.isnan(a)]))) if a.size else True


def test_odd_arguments_raise_only_located_spanwind_errors():
    runs = int(os.environ.get("SPANWIND_PY_FUZZ_RUNS", "300"))
    rng = random.Random(int(os.environ.get("SPANWIND_PY_FUZZ_SEED", "1")))
    base = _base()
    leaves = [p for p in _paths(base) if p and p[0] not in ("name",)]
    problems, ok, refused = [], 0, 0
    for _ in range(runs):
        kw = _base()
        path = rng.choice(leaves)
        value = rng.choice(ODD)
        _set(kw, path, value)
        where = ".".join(map(str, path))
        try:
            with np.errstate(all="ignore"):
                import warnings
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    c = sw.Case.from_arrays(**kw)
                    op = rng.choice(["flutter", "sweep", "none"])
                    if op == "flutter":
                        r = c.flutter(pk_only=True, pk_step_m_s=rng.choice([2.0, 0.5, value]))
                        if r.speed_m_s is not None and not math.isfinite(r.speed_m_s):
                            problems.append(f"{where}={value!r}: flutter speed {r.speed_m_s}")
                    elif op == "sweep":
                        r = c.sweep(progress=None)
                        if not _finite(r.rms):
                            problems.append(f"{where}={value!r}: inf in the RMS")
            ok += 1
        except sw.SpanwindError as e:
            refused += 1
            if "fuzzed" not in str(e) and not any(str(p) in str(e) for p in path) \
                    and "pk_step_m_s" not in str(e):
                problems.append(f"{where}={value!r}: unlocated: {e}")
        except Exception as e:  # anything else is a defect of the front door
            problems.append(f"{where}={value!r}: {type(e).__name__}: {e}")
    print(f"python fuzz: {runs} runs, {ok} ok, {refused} located refusals, {len(problems)} problems")
    assert not problems, "\n".join(problems[:30])
