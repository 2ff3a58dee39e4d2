"""spanwind: wind-induced vibration and aeroelastic stability of long-span bridges.

The Python face of the spanwind library (Rust), after the frequency-domain method of the
doctoral thesis "Frequency-domain approach for calculating wind-induced vibration and
aeroelastic stability characteristics of long-span bridges" (Laboratory of Bridge Engineering,
Helsinki University of Technology):

* :class:`Case` -- a validated case, from a TOML file (:meth:`Case.load`) or from arrays
  (:meth:`Case.from_arrays`, the output of an FE program without writing files);
* :meth:`Case.flutter` -- flutter onset by the spectral-peak and p-k methods (Eq. 17-20, 49-56);
* :meth:`Case.sweep` -- the whole wind-speed sweep of ``spanwind run`` (static response,
  divergence, in-wind modes, buffeting with all 18 derivatives, vortex shedding, signature
  turbulence, the combined response of Eq. 119) as NumPy arrays with named axes;
* :func:`synth` -- the turbulence field of ``spanwind synth`` (the same numbers for the same seed);
* :func:`rig` and :func:`identify` -- section-model records and the instrumental-variable
  identification of thesis section 4.1;
* :meth:`Case.verify` -- the time-domain cross-check of ``spanwind verify``.

Every result writes the same files as the command line (``result.write(folder)``): the report
layer is the library's, shared by both. Units are SI and stated in the names; DOFs are
(xi, eta, theta) = along-wind, vertical *down*, rotation nose-up. Errors are
:class:`SpanwindError` (a ``ValueError``) with the command line's located message. The GIL is
released while the library works; ``progress`` takes a callable ``f(stage, done, total)`` or
``True`` for a tqdm bar when tqdm is installed.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _spanwind as _core
from ._spanwind import SpanwindError, __version__

# Importable by the name pickle records, so an error raised in a worker process (a
# ProcessPoolExecutor, Dask) reaches the caller with its message.
SpanwindError.__module__ = "spanwind"

__all__ = [
    "Case",
    "FlutterResult",
    "SweepResult",
    "Field",
    "Record",
    "Identification",
    "VerifyResult",
    "SpanwindError",
    "SpanwindWarning",
    "synth",
    "rig",
    "read_records",
    "identify",
    "DOFS",
    "DERIVATIVE_ORDERS",
    "MECHANISMS",
    "FLUTTER_DERIVATIVES",
    "__version__",
]

#: Names of the three DOFs of a node: along-wind, vertical (down), rotation (nose-up).
DOFS = ("xi", "eta", "theta")
#: Names of the time derivatives of a statistic: displacement, velocity, acceleration.
DERIVATIVE_ORDERS = ("displacement", "velocity", "acceleration")
#: Names of the response mechanisms (thesis ch. 3, Eq. 119).
MECHANISMS = ("buffeting", "signature", "vortex", "combined")
#: The columns of a flutter-derivative table, after ``reduced_velocity`` = U/(nB).
FLUTTER_DERIVATIVES = tuple(
    f"{g}{k}" for g in ("P", "H", "A") for k in range(1, 7)
)

ProgressArg = Union[None, bool, Callable[[str, int, int], Any]]


class SpanwindWarning(UserWarning):
    """What the command line prints as ``warning: ...`` when it loads a case: the loader's
    stated choices (a coefficient not given, taken as 0) and data that contradict each other.
    Emitted once per warning when a case is loaded or built; also listed by
    :meth:`Case.warnings`."""


def _progress(progress: ProgressArg):
    """A callback for the library: a callable as given, ``True`` a tqdm bar (if installed)."""
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    try:
        from tqdm.auto import tqdm  # type: ignore
    except ImportError:  # no tqdm: no bar, the work is the same
        return None
    bars: Dict[str, Any] = {}

    def cb(stage: str, done: int, total: int) -> None:
        bar = bars.get(stage)
        if bar is None:
            bar = bars[stage] = tqdm(total=total, desc=stage)
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()

    return cb


def _optional(module: str):
    try:
        return __import__(module)
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            f"{module} is needed for this method: pip install {module}"
        ) from e


# --------------------------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------------------------


class Case:
    """A loaded and validated case: structure (nodes, members, modes), section aerodynamics
    (static coefficients, flutter derivatives, admittance) and the site (profile, ESDU or
    von Karman turbulence, coherence); thesis section 2.4.

    Build one with :meth:`load` (a TOML case file, as the command line reads) or
    :meth:`from_arrays`.
    """

    def __init__(self, handle: "_core.CaseHandle", recipe: Optional[tuple] = None):
        self._h = handle
        # How to build this case again (a pickled case is rebuilt, and validated, from it).
        self._recipe = recipe

    def __reduce__(self):
        if self._recipe is None:
            raise TypeError("this Case has no recipe to be pickled from; build it with "
                            "Case.load or Case.from_arrays")
        return (_rebuild_case, (self._recipe,))

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Case":
        """Loads and validates a TOML case file (the README's "Case files"). Raises
        :class:`SpanwindError` naming the file, the field, the value and what is expected.
        Its warnings (as the command line prints them) are emitted as
        :class:`SpanwindWarning`."""
        path = os.path.abspath(os.fspath(path))
        return cls._warned(_core.load_case(path), ("load", path))

    @classmethod
    def _warned(cls, handle: "_core.CaseHandle", recipe: tuple) -> "Case":
        import warnings

        for w in handle.warnings():
            warnings.warn(w, SpanwindWarning, stacklevel=3)
        return cls(handle, recipe)

    @classmethod
    def from_arrays(
        cls,
        *,
        nodes_xyz_m: Any,
        mode_shapes: Any,
        frequencies_hz: Sequence[float],
        members: Sequence[Dict[str, Any]],
        site: Dict[str, Any],
        modal_masses: Union[None, str, Sequence[float]] = None,
        damping_ratio: Union[float, Sequence[float]] = 0.005,
        node_ids: Optional[Sequence[int]] = None,
        analysis: Optional[Dict[str, Any]] = None,
        title: Optional[str] = None,
        name: str = "<arrays>",
    ) -> "Case":
        """A case from arrays, validated exactly as a case file is.

        Parameters
        ----------
        nodes_xyz_m : (N, 3) array
            Node coordinates, m (the site's ``wind_along`` axis names the wind direction).
        mode_shapes : (N, 3, M) array
            Mode shapes in the DOFs (xi, eta, theta) of each node: along-wind m, vertical
            *down* m, rotation nose-up rad (thesis Eq. 7), per unit modal coordinate.
        frequencies_hz : (M,) sequence
            Still-air natural frequencies, Hz.
        members : list of dict
            One dict per member with the keys of a case file's ``[[members]]`` table
            (``kind``, ``nodes`` (node ids) or ``node_range``, ``width_m``, ``coefficients``,
            ``flutter``, ``admittance``, ...). A flutter-derivative table is passed as
            ``derivatives``: a pandas DataFrame or a dict of columns with
            ``reduced_velocity`` = U/(nB) and all 18 of P1..P6, H1..H6, A1..A6 (thesis
            Eq. 17-20; no other column), or an (R, 19) array in the order of
            :data:`FLUTTER_DERIVATIVES`. With ``derivatives`` the member's
            ``flutter.source`` is ``"table"`` (another source given with it is an error).
        site : dict
            The keys of ``[site]`` (latitude_deg, z0_m, reference_height_m, wind_along,
            turbulence = {...}, coherence = {...}, ...).
        modal_masses : None, "from-members" or (M,) sequence
            None: the shapes are mass-normalised (unit modal masses); "from-members":
            computed from the members' mass_kg_m and inertia_kg_m2_m; else kg (kg m^2).
        damping_ratio : float or (M,) sequence
            Structural damping ratios.
        node_ids : (N,) sequence of int, optional
            Node ids (default 1..N), the ids ``members`` and ``analysis.output_nodes`` use.
        analysis : dict, optional
            The keys of ``[analysis]`` (wind_speeds_m_s, output_nodes, frequency_max_hz, ...).
        title : str, optional
        name : str
            How messages name this case (in place of a file name).
        """
        xyz = _numbers(nodes_xyz_m, f"{name}: nodes_xyz_m", "coordinates in m")
        shapes = _numbers(mode_shapes, f"{name}: mode_shapes", "mode-shape values", finite=False)
        if xyz.ndim != 2 or xyz.shape[1] != 3:
            raise SpanwindError(f"{name}: nodes_xyz_m: shape {xyz.shape}; expected (N, 3) in m")
        n = xyz.shape[0]
        if shapes.ndim != 3 or shapes.shape[0] != n or shapes.shape[1] != 3:
            raise SpanwindError(
                f"{name}: mode_shapes: shape {shapes.shape}; expected (N, 3, M) = ({n}, 3, M) "
                "in the DOFs (xi, eta, theta)"
            )
        m = shapes.shape[2]
        freqs = np.atleast_1d(_numbers(frequencies_hz, f"{name}: frequencies_hz", "frequencies in Hz"))
        if freqs.shape != (m,):
            raise SpanwindError(
                f"{name}: frequencies_hz: {freqs.shape[0]} values for {m} modes; expected one per mode"
            )
        if node_ids is None:
            ids = np.arange(1, n + 1)
        else:
            ids = np.atleast_1d(_numbers(node_ids, f"{name}: node_ids", "whole-number node ids"))
            if ids.shape == (n,) and np.any(ids != np.round(ids)):
                k = int(np.flatnonzero(ids != np.round(ids))[0])
                raise SpanwindError(f"{name}: node_ids[{k}]: {ids[k]}; expected whole-number node ids")
        if ids.shape != (n,):
            raise SpanwindError(
                f"{name}: node_ids: {ids.shape[0]} ids for {n} nodes; expected one per node"
            )
        bad = np.argwhere(~np.isfinite(shapes))
        if len(bad):
            i, d, j = (int(v) for v in bad[0])
            raise SpanwindError(
                f"{name}: mode_shapes[{i}, {d}, {j}] (node {int(ids[i])}, {DOFS[d]}, mode {j + 1}): "
                f"{shapes[i, d, j]}; expected finite mode-shape values"
                + (f" ({len(bad)} such cells)" if len(bad) > 1 else "")
            )
        if isinstance(members, (dict, str, bytes)) or not isinstance(members, Sequence):
            raise SpanwindError(
                f"{name}: members: a {type(members).__name__}; expected a list of dicts, one per "
                "member (the keys of a case file's [[members]] table)"
            )
        for i, mem in enumerate(members):
            if not isinstance(mem, dict):
                raise SpanwindError(
                    f"{name}: members[{i}]: a {type(mem).__name__}; expected a dict of the keys "
                    "of a case file's [[members]] table"
                )
        for key, v in (("site", site), ("analysis", analysis)):
            if v is not None and not isinstance(v, dict):
                raise SpanwindError(
                    f"{name}: {key}: a {type(v).__name__}; expected a dict of the keys of [{key}]"
                )
        headers = ["node", "x", "y", "z"] + [
            f"mode{j + 1}_{d}" for j in range(m) for d in DOFS
        ]
        table = np.column_stack(
            [ids.astype(float), xyz, shapes.transpose(0, 2, 1).reshape(n, 3 * m)]
        )
        tables: Dict[str, Tuple[List[str], np.ndarray]] = {
            "mode_shapes": (headers, np.ascontiguousarray(table))
        }
        modes: Dict[str, Any] = {
            "shapes": "mode_shapes",
            "node_column": "node",
            "column": "mode{mode}_{dof}",
            "xi": "xi",
            "eta": "eta",
            "theta": "theta",
            "frequencies_hz": [float(f) for f in freqs],
        }
        if modal_masses is None:
            modes["modal_mass"] = "mass-normalised"
        elif isinstance(modal_masses, str):
            modes["modal_mass"] = modal_masses
        else:
            modes["modal_mass"] = np.atleast_1d(
                _numbers(modal_masses, f"{name}: modal_masses", "modal masses in kg (kg m^2)")
            ).tolist()
        z = _numbers(damping_ratio, f"{name}: damping_ratio", "damping ratios (fractions of critical)")
        if z.ndim == 0:
            modes["damping_ratio"] = float(z)
        else:
            modes["damping_ratios"] = z.tolist()
        mem_out = []
        for i, mem in enumerate(members):
            mem = dict(mem)
            der = mem.pop("derivatives", None)
            if der is not None:
                key = f"members[{i}].derivatives"
                tables[key] = _derivative_table(der, f"{name}: {key}")
                fl = dict(mem.get("flutter", {}))
                if fl.get("source", "table") != "table":
                    raise SpanwindError(
                        f"{name}: members[{i}].flutter.source: {fl['source']!r} given with "
                        f"members[{i}].derivatives; expected source = \"table\" (or no "
                        "source) with a derivative table, or no derivatives"
                    )
                if "file" in fl:
                    raise SpanwindError(
                        f"{name}: members[{i}].flutter.file: given with members[{i}].derivatives; "
                        "expected one table: the file or the derivatives"
                    )
                fl["source"] = "table"
                fl["file"] = key
                mem["flutter"] = fl
            mem_out.append(mem)
        doc: Dict[str, Any] = {
            "site": site,
            "nodes": {"file": "mode_shapes", "id_column": "node"},
            "members": mem_out,
            "modes": modes,
            "analysis": analysis or {},
        }
        if title is not None:
            doc["title"] = title
        doc = _plain(_drop_none(doc), f"{name}: ")
        text = json.dumps(doc, allow_nan=False)
        return cls._warned(_core.case_from_json(text, name, tables), ("json", text, name, tables))

    # -- what it holds -----------------------------------------------------------------------
    @property
    def title(self) -> str:
        return self._h.title

    @property
    def path(self) -> str:
        """The case file (or the name given to :meth:`from_arrays`)."""
        return self._h.path

    @property
    def node_ids(self) -> np.ndarray:
        """Ids of the loaded and reported nodes, in the model's order."""
        return self._h.node_ids

    @property
    def nodes_xyz_m(self) -> np.ndarray:
        """Node coordinates (N, 3), m."""
        return self._h.node_xyz_m

    @property
    def mode_shapes(self) -> np.ndarray:
        """Mode shapes (N, 3, M) in (xi, eta, theta), as normalised by the case."""
        return self._h.mode_shapes

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self._h.frequencies_hz

    @property
    def damping_ratios(self) -> np.ndarray:
        return self._h.damping_ratios

    @property
    def wind_speeds_m_s(self) -> np.ndarray:
        """The speeds of the case's sweep (``analysis.wind_speeds``), m/s."""
        return self._h.wind_speeds_m_s

    @property
    def output_node_ids(self) -> np.ndarray:
        return self._h.output_node_ids

    def warnings(self) -> List[str]:
        """What ``spanwind check`` warns of: data that contradict each other (a table whose
        quasi-steady entries disagree with the static coefficients, say)."""
        return list(self._h.warnings())

    def with_speeds(self, speeds_m_s: Sequence[float]) -> "Case":
        """The same case with another list of wind speeds (ascending), m/s."""
        speeds = _speeds(speeds_m_s, "speeds_m_s")
        recipe = None if self._recipe is None else ("speeds", self._recipe, speeds)
        return Case(self._h.with_speeds(speeds), recipe)

    def __repr__(self) -> str:
        return (
            f"<spanwind.Case {self.title!r}: {len(self.node_ids)} nodes, "
            f"{len(self.frequencies_hz)} modes, {len(self.wind_speeds_m_s)} speeds>"
        )

    # -- analyses ----------------------------------------------------------------------------
    def flutter(
        self,
        *,
        speeds_m_s: Optional[Sequence[float]] = None,
        pk_step_m_s: float = 2.0,
        pk_only: bool = False,
        progress: ProgressArg = None,
    ) -> "FlutterResult":
        """Flutter onset by both methods, as ``spanwind flutter``: (a) the spectral-peak method
        of thesis section 2.3.3 (the half-power width of each modal response peak, Eq. 49-56,
        goes to zero) and (b) p-k complex eigenvalues with all 18 derivatives (Eq. 17-20),
        searched to 1.3 x the top speed."""
        case = self if speeds_m_s is None else self.with_speeds(speeds_m_s)
        js, text = case._h.flutter(
            _scalar(pk_step_m_s, "pk_step_m_s", "a speed step in m/s"), bool(pk_only), _progress(progress)
        )
        return FlutterResult(js, text)

    def sweep(
        self,
        speeds_m_s: Optional[Sequence[float]] = None,
        *,
        dense: bool = False,
        grid_refine: float = 1.0,
        max_memory_gib: float = 8.0,
        progress: ProgressArg = None,
    ) -> "SweepResult":
        """The wind-speed sweep of ``spanwind run`` (thesis Fig. 7) at the case's speeds or
        ``speeds_m_s``: static response and divergence (Eq. 64-65), in-wind modes, coupled
        buffeting with admittance, coherence and the App. A load correction (Eq. 24-56),
        statistics and peak factors (Eq. 57-63), flutter by both methods, vortex shedding
        (Eq. 86-91), signature turbulence (Eq. 95-96) and the combined response (Eq. 119).

        ``dense`` uses every pair's coherence (the oracle of the fast paths); ``grid_refine``
        divides the fixed grid's spacings (the adaptive grid's tolerance by its square)."""
        case = self if speeds_m_s is None else self.with_speeds(speeds_m_s)
        h = case._h.sweep(
            bool(dense),
            _scalar(grid_refine, "grid_refine", "a refinement factor"),
            _scalar(max_memory_gib, "max_memory_gib", "a memory limit in GiB"),
            _progress(progress),
        )
        return SweepResult(h, case)

    def verify(
        self,
        speeds_m_s: Sequence[float] = (),
        *,
        checks: Sequence[str] = ("buffeting", "flutter", "vortex"),
        seeds: Optional[int] = None,
        resolve: Optional[float] = None,
        dofs: Sequence[str] = ("xi", "eta", "theta"),
        max_minutes: float = 120.0,
        record_s: float = 600.0,
        dt_s: float = 0.1,
        vortex_speeds_m_s: Optional[Sequence[float]] = None,
        vortex_record_s: float = 3600.0,
        progress: ProgressArg = None,
    ) -> "VerifyResult":
        """The time-domain cross-check of ``spanwind verify``: (a) buffeting RMS from seeded
        records against the frequency domain at the Šidák level of all judged lines, every
        line with its resolution (the smallest relative difference it detects with 80 %
        probability); (b) the flutter onset from simulated free decays (within 2 %); (c)
        vortex lock-in against the fixed point of Eq. 86-91 (within 10 %).

        The records: ``seeds`` fixed records (seeds 1..``seeds``) of ``record_s``, or, without
        ``seeds``, as many records (and, where the lightest-damped mode needs it, as long,
        ``record_s`` × 2^k) as make every line of ``dofs`` resolve ``resolve`` (relative,
        default 0.02 = 2 %, as the CLI's ``--resolve``); refused when the estimated time of the
        records passes ``max_minutes``. ``report["resolve"]`` says what was chosen."""
        checks = tuple(checks)
        bad = [c for c in checks if c not in ("buffeting", "flutter", "vortex")]
        if bad:
            raise SpanwindError(
                f"checks: {bad}; expected any of 'buffeting', 'flutter', 'vortex'"
            )
        speeds = _speeds(speeds_m_s, "speeds_m_s") if "buffeting" in checks else []
        if "buffeting" in checks and not speeds:
            raise SpanwindError(
                "speeds_m_s: empty; expected the speeds of the buffeting check (or leave "
                "'buffeting' out of checks)"
            )
        h = self._h.verify(
            speeds,
            "flutter" in checks,
            "vortex" in checks,
            None if vortex_speeds_m_s is None else _speeds(vortex_speeds_m_s, "vortex_speeds_m_s"),
            None if seeds is None else _scalar(seeds, "seeds", "a whole number of records ≥ 1", integer=True),
            _scalar(record_s, "record_s", "a record length in s"),
            _scalar(dt_s, "dt_s", "a time step in s"),
            _scalar(vortex_record_s, "vortex_record_s", "a record length in s"),
            _progress(progress),
            None if resolve is None else _scalar(resolve, "resolve", "a relative resolution (0.02 = 2 %)"),
            [str(d) for d in dofs],
            _scalar(max_minutes, "max_minutes", "a time limit in minutes"),
        )
        return VerifyResult(h)


def _rebuild_case(recipe: tuple) -> "Case":
    """A case from the recipe :meth:`Case.__reduce__` pickles: loaded or built again (and
    validated) exactly as it was first."""
    kind = recipe[0]
    if kind == "load":
        return Case(_core.load_case(recipe[1]), recipe)
    if kind == "json":
        _, text, name, tables = recipe
        return Case(_core.case_from_json(text, name, tables), recipe)
    if kind == "speeds":
        base = _rebuild_case(recipe[1])
        return Case(base._h.with_speeds(recipe[2]), recipe)
    raise SpanwindError(f"a pickled case of unknown kind {kind!r}")


def _numbers(value: Any, where: str, what: str, finite: bool = True) -> np.ndarray:
    """``value`` as a float array, strictly: numbers only (a string such as ``"0.1"`` is
    refused, as the case file refuses it), finite unless ``finite=False``; the message names
    ``where`` and the first bad element."""
    if isinstance(value, (str, bytes)):
        raise SpanwindError(f"{where}: {value!r} is text; expected {what}")
    try:
        raw = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise SpanwindError(f"{where}: cannot be read as an array ({e}); expected {what}") from None
    if raw.dtype.kind not in "biuf":
        raise SpanwindError(
            f"{where}: holds {raw.dtype.kind == 'U' and 'text' or raw.dtype} values; expected {what}"
        )
    a = raw.astype(float)
    if finite and not np.all(np.isfinite(a)):
        k = tuple(int(v) for v in np.argwhere(~np.isfinite(a))[0]) if a.ndim else ()
        at = f"[{', '.join(map(str, k))}]" if k else ""
        raise SpanwindError(f"{where}{at}: {a[k] if k else float(a)}; expected finite {what}")
    return a


def _scalar(value: Any, where: str, what: str, integer: bool = False) -> Any:
    """One number, strictly (no text, no NaN): a float, or with ``integer`` a whole number
    ≥ 0 (a seed, an index); the message names ``where``."""
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes)) or np.ndim(value) != 0:
        raise SpanwindError(f"{where}: {value!r}; expected {what}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SpanwindError(f"{where}: {value!r}; expected {what}") from None
    if not np.isfinite(v):
        raise SpanwindError(f"{where}: {v}; expected {what}")
    if integer:
        if v != round(v) or v < 0 or v > 2**63 - 1:
            raise SpanwindError(f"{where}: {value!r}; expected {what}")
        return int(v)
    return v


def _speeds(value: Any, where: str) -> List[float]:
    """A list of wind speeds in m/s from a sequence (a single number is one speed)."""
    a = np.atleast_1d(_numbers(value, where, "wind speeds in m/s"))
    if a.ndim != 1:
        raise SpanwindError(f"{where}: shape {a.shape}; expected a list of wind speeds in m/s")
    return a.tolist()


def _plain(v: Any, where: str, path: str = "") -> Any:
    """A case document as plain JSON values: numpy scalars and arrays converted, every number
    finite (a NaN is named by its field path, ``members[0].width_m``, before it reaches the
    library)."""
    if isinstance(v, dict):
        out = {}
        for k, x in v.items():
            if not isinstance(k, str):
                raise SpanwindError(f"{where}{path or 'document'}: key {k!r}; expected text keys")
            out[k] = _plain(x, where, f"{path}.{k}" if path else k)
        return out
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x, where, f"{path}[{i}]") for i, x in enumerate(v)]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            raise SpanwindError(f"{where}{path}: {float(v)}; expected a finite number")
        return float(v)
    if v is None or isinstance(v, str):
        return v
    raise SpanwindError(
        f"{where}{path}: a {type(v).__name__}; expected a number, text, a list or a dict"
    )


def _drop_none(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _drop_none(x) for k, x in v.items() if x is not None}
    if isinstance(v, (list, tuple)):
        return [_drop_none(x) for x in v]
    return v


def _derivative_table(der: Any, where: str) -> Tuple[List[str], np.ndarray]:
    """(headers, rows) of a flutter-derivative table given as a DataFrame, a dict of columns
    or an (R, 19) array."""
    what = "numbers (U/(nB) and the derivatives)"
    if hasattr(der, "columns") and hasattr(der, "to_numpy"):  # a pandas DataFrame
        headers = [str(c) for c in der.columns]
        cols = [_numbers(der[c].to_numpy(), f"{where}[{c!r}]", what, finite=False) for c in der.columns]
        return headers, np.ascontiguousarray(np.column_stack(cols))
    if isinstance(der, dict):
        headers = [str(k) for k in der]
        cols = [_numbers(der[k], f"{where}[{k!r}]", what, finite=False) for k in der]
        if len({c.shape for c in cols}) != 1 or cols[0].ndim != 1:
            raise SpanwindError(f"{where}: columns of different lengths; expected equal 1-D columns")
        return headers, np.ascontiguousarray(np.column_stack(cols))
    a = _numbers(der, where, what, finite=False)
    if a.ndim != 2 or a.shape[1] != 1 + len(FLUTTER_DERIVATIVES):
        raise SpanwindError(
            f"{where}: an array of shape {a.shape}; expected (R, 19): reduced_velocity, "
            "P1..P6, H1..H6, A1..A6"
        )
    return ["reduced_velocity", *FLUTTER_DERIVATIVES], np.ascontiguousarray(a)


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------


class FlutterResult:
    """The flutter onset by both methods and the in-wind modes (p-k) against speed.

    Attributes
    ----------
    speed_m_s, frequency_hz, mode : onset (mode 1-based), None where none was found
    methods : dict with ``spectral_peak`` and ``pk_eigen`` onsets
    agreement_percent : |U_a - U_b| / U_b in per cent, when both found one
    searched_to_m_s : the highest speed searched (1.3 x the top speed)
    warnings : what ``spanwind flutter`` warns of (the two methods disagree by more than 1 %, or
        only one found an onset)
    speeds_m_s : (S,) speeds of the p-k solution
    modal_frequency_hz, modal_damping : (S, M) in-wind frequency and damping ratio (NaN where
        a branch ended)
    """

    def __init__(self, js: str, text: str):
        d = json.loads(js)
        self._json = js
        self._d = d
        self._text = text
        self.title: str = d["title"]
        self.speed_m_s: Optional[float] = d["speed_m_s"]
        self.frequency_hz: Optional[float] = d["frequency_hz"]
        self.mode: Optional[int] = d["mode"]
        self.methods: Dict[str, Any] = d["method"]
        self.agreement_percent: Optional[float] = d["agreement_percent"]
        self.searched_to_m_s: Optional[float] = d["searched_to_m_s"]
        self.warnings: List[str] = list(d.get("warnings", []))
        modes = d["modes"]
        self.speeds_m_s = np.asarray(modes[0]["speeds_m_s"] if modes else [], dtype=float)
        nan = float("nan")
        self.modal_frequency_hz = np.array(
            [[nan if v is None else v for v in m["frequency_hz"]] for m in modes], dtype=float
        ).T
        self.modal_damping = np.array(
            [[nan if v is None else v for v in m["damping_ratio"]] for m in modes], dtype=float
        ).T
        self.branch_ended_m_s = [m["branch_ended_m_s"] for m in modes]

    def to_dict(self) -> Dict[str, Any]:
        """The JSON object of ``spanwind flutter --json``."""
        return json.loads(json.dumps(self._d))

    def to_json(self) -> str:
        """The exact text ``spanwind flutter --json`` prints (without its newline)."""
        return self._json

    def to_dataframe(self):
        """In-wind modes as a long table: speed_m_s, mode, frequency_hz, damping_ratio."""
        pd = _optional("pandas")
        s, m = self.modal_frequency_hz.shape
        return pd.DataFrame(
            {
                "speed_m_s": np.repeat(self.speeds_m_s, m),
                "mode": np.tile(np.arange(1, m + 1), s),
                "frequency_hz": self.modal_frequency_hz.ravel(),
                "damping_ratio": self.modal_damping.ravel(),
            }
        )

    def __str__(self) -> str:
        return self._text

    def __repr__(self) -> str:
        if self.speed_m_s is None:
            return f"<FlutterResult: none below {self.searched_to_m_s} m/s>"
        return (
            f"<FlutterResult: {self.speed_m_s:.3f} m/s, {self.frequency_hz:.4f} Hz, "
            f"mode {self.mode}>"
        )


class SweepResult:
    """The result of :meth:`Case.sweep`; arrays with named axes (see each attribute).

    Axes: speed (the sweep's speeds), node (output nodes), dof (:data:`DOFS`), order
    (:data:`DERIVATIVE_ORDERS`), mechanism (:data:`MECHANISMS`), mode.
    """

    def __init__(self, handle: "_core.SweepHandle", case: Case):
        self._h = handle
        self.case = case
        self.speeds_m_s: np.ndarray = handle.speeds_m_s
        #: False at or above flutter or divergence: no buffeting response there (NaN).
        self.stable = np.asarray(handle.stable, dtype=bool)
        self.node_ids: np.ndarray = handle.output_node_ids
        #: (speed, node, dof, order) RMS of displacement, velocity, acceleration (Eq. 57-58).
        self.rms: np.ndarray = handle.stats("rms")
        #: (speed, node, dof, order) peak factors g (Eq. 63).
        self.peak_factor: np.ndarray = handle.stats("peak_factor")
        #: (speed, node, dof, order) dynamic peaks g sigma.
        self.peak: np.ndarray = handle.stats("peak")
        #: (speed, node, dof) mean zero up-crossing rate of displacement (Eq. 62), Hz.
        self.upcrossing_hz: np.ndarray = handle.upcrossing_hz
        #: (speed, static node, 3) static response xi m, eta m, theta rad (Eq. 64-65).
        self.static_response: np.ndarray = handle.static_response
        self.static_node_ids = np.asarray(handle.static_node_ids, dtype=np.int64)
        #: (speed, mode) RMS of the modal coordinates (Eq. 57).
        self.modal_rms: np.ndarray = handle.modal_rms
        ms, mf, md = handle.modes()
        #: In-wind modes (p-k): speeds (extended to 1.3 x the top), (speed, mode) frequency
        #: Hz and damping ratio.
        self.mode_speeds_m_s: np.ndarray = ms
        self.modal_frequency_hz: np.ndarray = mf
        self.modal_damping: np.ndarray = md
        self.summary: Dict[str, Any] = json.loads(handle.summary_json())
        fl = self.summary["flutter"]
        self.flutter_speed_m_s: Optional[float] = fl["speed_m_s"]
        self.flutter_frequency_hz: Optional[float] = fl["frequency_hz"]
        self.flutter_mode: Optional[int] = fl["mode"]
        self.divergence_speed_m_s: Optional[float] = self.summary["divergence_speed_m_s"]
        self.warnings: List[str] = list(handle.warnings())

    def mechanisms(self, what: str = "rms") -> np.ndarray:
        """(speed, node, dof, mechanism, order): ``what`` = "rms", "peak_factor" or "peak" of
        buffeting, signature turbulence, vortex shedding and the combination of Eq. 119."""
        return self._h.mechanisms(what)

    def spectra(self, i: int) -> Tuple[np.ndarray, np.ndarray]:
        """(frequency grid Hz, (node, dof, frequency) displacement spectra, one-sided per Hz,
        Eq. 54-56) at speed index ``i``; the adaptive grid differs between speeds."""
        return self._h.spectra(_scalar(i, "i", "a speed index (a whole number ≥ 0)", integer=True))

    def modal_correlation(self, i: int) -> np.ndarray:
        """(order, mode, mode) modal correlation coefficients mu (Eq. 60) at speed index i."""
        return self._h.modal_correlation(_scalar(i, "i", "a speed index (a whole number ≥ 0)", integer=True))

    @property
    def vortex_modes(self) -> List[List[Dict[str, Any]]]:
        """Per speed, per mode: the vortex-induced response (Eq. 86-91) as in summary.json."""
        return [s["vortex_modes"] for s in self.summary["speeds"]]

    @property
    def signature_modes(self) -> List[List[Dict[str, Any]]]:
        """Per speed, per mode: the signature-turbulence response (Eq. 95-96)."""
        return [s["signature_modes"] for s in self.summary["speeds"]]

    def summary_json(self) -> str:
        """summary.json of ``spanwind run``, as text."""
        return self._h.summary_json()

    def write(self, out: Union[str, os.PathLike]) -> None:
        """Writes the files of ``spanwind run`` into ``out``: summary.json, rms.csv, static.csv,
        modes.csv, spectra.csv, mechanisms.csv and the PNG charts (the same bytes)."""
        self._h.write(os.fspath(out))

    def to_dataframe(self):
        """The buffeting statistics as rms.csv's long table: speed_m_s, node, dof, rms_disp,
        rms_vel, rms_acc, peak_factor_*, peak_*, upcrossing_disp_hz; the stable speeds only
        (as in rms.csv: none is computed at or above flutter or divergence)."""
        pd = _optional("pandas")
        s, n, d, _ = self.rms.shape
        cols: Dict[str, Any] = {
            "speed_m_s": np.repeat(self.speeds_m_s, n * d),
            "node": np.tile(np.repeat(self.node_ids, d), s),
            "dof": np.tile(np.array(DOFS), s * n),
        }
        for name, arr in (("rms", self.rms), ("peak_factor", self.peak_factor), ("peak", self.peak)):
            for g, suffix in enumerate(("disp", "vel", "acc")):
                cols[f"{name}_{suffix}"] = arr[..., g].ravel()
        cols["upcrossing_disp_hz"] = self.upcrossing_hz.ravel()
        keep = np.repeat(self.stable, n * d)
        return pd.DataFrame(cols)[keep].reset_index(drop=True)

    def to_xarray(self):
        """The statistics as an xarray Dataset with coordinates speed_m_s, node, dof, order,
        mechanism, mode."""
        xr = _optional("xarray")
        coords = {
            "speed_m_s": self.speeds_m_s,
            "node": self.node_ids,
            "dof": list(DOFS),
            "order": list(DERIVATIVE_ORDERS),
            "mechanism": list(MECHANISMS),
            "mode": np.arange(1, self.modal_rms.shape[1] + 1),
        }
        dims4 = ("speed_m_s", "node", "dof", "order")
        return xr.Dataset(
            {
                "rms": (dims4, self.rms),
                "peak_factor": (dims4, self.peak_factor),
                "peak": (dims4, self.peak),
                "upcrossing_hz": (dims4[:3], self.upcrossing_hz),
                "mechanism_rms": (
                    ("speed_m_s", "node", "dof", "mechanism", "order"),
                    self.mechanisms("rms"),
                ),
                "modal_rms": (("speed_m_s", "mode"), self.modal_rms),
            },
            coords=coords,
            attrs={"title": self.case.title},
        )

    def __repr__(self) -> str:
        return (
            f"<SweepResult {self.case.title!r}: {len(self.speeds_m_s)} speeds, "
            f"flutter {self.flutter_speed_m_s} m/s, divergence {self.divergence_speed_m_s} m/s>"
        )


class VerifyResult:
    """The time-domain cross-check: :attr:`passed`, every number in :attr:`report` (the
    content of verify.json) and :meth:`write` for verify.md, verify.json and the charts."""

    def __init__(self, handle: "_core.VerifyHandle"):
        self._h = handle
        self.report: Dict[str, Any] = json.loads(handle.json())
        self.passed: bool = handle.passed

    def write(self, out: Union[str, os.PathLike]) -> None:
        self._h.write(os.fspath(out))

    def buffeting_table(self):
        """The buffeting lines (a) as a pandas DataFrame."""
        pd = _optional("pandas")
        return pd.DataFrame(self.report["buffeting"])

    def __repr__(self) -> str:
        return f"<VerifyResult: {'pass' if self.passed else 'FAIL'}>"


@dataclass
class Field:
    """A synthesised turbulence field: u and w fluctuations, (point, step) m/s, at the loaded
    points (thesis Eq. 42-48). ``seed`` is the seed that made it."""

    node: np.ndarray
    lateral_m: np.ndarray
    height_m: np.ndarray
    mean_speed_m_s: np.ndarray
    u: np.ndarray
    w: np.ndarray
    dt_s: float
    seed: int
    report: Dict[str, Any] = field(default_factory=dict)
    _h: Any = field(default=None, repr=False, compare=False)

    @property
    def time_s(self) -> np.ndarray:
        return np.arange(self.u.shape[1]) * self.dt_s

    def write(self, path: Union[str, os.PathLike], format: str = "csv") -> None:
        """Writes the field as ``spanwind synth --out PATH --format csv|bin`` does (the same
        bytes), with its JSON side file ``PATH.json`` (seed, points)."""
        self._h.write(os.fspath(path), format)

    def write_plots(self, folder: Union[str, os.PathLike]) -> None:
        """The check charts of ``spanwind synth --plots``: Welch spectra, u-w co-spectrum and
        co-coherence of this record against their targets."""
        self._h.write_plots(os.fspath(folder))


def synth(
    case: Case,
    speed_m_s: float,
    duration_s: float = 600.0,
    dt_s: float = 0.1,
    seed: int = 1,
    *,
    dense: bool = False,
    progress: ProgressArg = None,
    max_memory_gib: float = 8.0,
) -> Field:
    """The turbulence field of ``spanwind synth`` at mean speed ``speed_m_s`` (at the
    reference height): the same numbers as the command line for the same seed. The request
    is checked by the library as the command line's is (the same ranges and messages, with the
    fields named as here); a field needing more than ``max_memory_gib`` is refused before any
    allocation."""
    d, h = case._h.synth(
        _scalar(speed_m_s, "speed_m_s", "a mean wind speed in m/s"),
        _scalar(duration_s, "duration_s", "a duration in s"),
        _scalar(dt_s, "dt_s", "a time step in s"),
        _scalar(seed, "seed", "a whole number ≥ 0", integer=True),
        bool(dense),
        _progress(progress),
        _scalar(max_memory_gib, "max_memory_gib", "a memory limit in GiB"),
    )
    report = json.loads(d.pop("report"))
    return Field(report=report, _h=h, **d)


class Record:
    """A trigger-release record of the section-model rig (thesis section 4.1): samples (n, 2)
    of the windward and leeward accelerometers, m/s^2, and the truth in :attr:`meta`."""

    def __init__(self, handle: "_core.RecordHandle"):
        self._h = handle
        self.speed_m_s: float = handle.speed_m_s
        self.seed: int = handle.seed
        self.dt_s: float = handle.dt_s
        self.meta: Dict[str, Any] = json.loads(handle.meta_json())

    @property
    def samples(self) -> np.ndarray:
        return self._h.samples

    @property
    def truth(self) -> Dict[str, float]:
        """The rig's true H1*-H4*, A1*-A4* at the in-wind frequencies."""
        return dict(zip(_RIG_NAMES, self.meta["truth"]["derivatives"]))

    def to_csv(self) -> str:
        """The record as ``spanwind rig`` writes it."""
        return self._h.to_csv()

    def __repr__(self) -> str:
        return f"<Record {self.speed_m_s} m/s, seed {self.seed}, {self.samples.shape[0]} samples>"


_RIG_NAMES = ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")


def rig(
    rig_file: Union[str, os.PathLike],
    speeds_m_s: Sequence[float],
    *,
    repeats: int = 5,
    record_s: float = 6.0,
    seed: int = 1,
    simulator: str = "rapier",
    progress: ProgressArg = None,
) -> List[Record]:
    """Trigger-release tests of the rig of ``rig_file`` (as ``spanwind rig``): rapier3d rigid
    body on eight springs, or the exact state-space reference; repeat k at the i-th speed
    uses seed ``seed + i * repeats + k`` (each record's ``seed``). A speed at or beyond the rig's flutter gives no record and a warning."""
    import warnings

    recs, skipped = _core.rig(
        os.fspath(rig_file),
        _speeds(speeds_m_s, "speeds_m_s"),
        _scalar(repeats, "repeats", "a whole number of records per speed ≥ 1", integer=True),
        _scalar(record_s, "record_s", "a record length in s"),
        _scalar(seed, "seed", "a whole number ≥ 0", integer=True),
        simulator,
        _progress(progress),
    )
    for u in skipped:
        warnings.warn(f"{u} m/s is at or beyond flutter of the rig: no free decay, no record")
    return [Record(r) for r in recs]


def read_records(folder: Union[str, os.PathLike]) -> List[Record]:
    """Every record_*.csv of a folder written by ``spanwind rig``, in name order."""
    folder = os.fspath(folder)
    names = sorted(
        n for n in os.listdir(folder) if n.startswith("record_") and n.endswith(".csv")
    )
    if not names:
        raise SpanwindError(
            f"{folder}: no record_*.csv files; expected the output of `spanwind rig`"
        )
    return [Record(_core.read_record(os.path.join(folder, n))) for n in names]


class Identification:
    """Identified derivatives of a set of records (thesis section 4.1.3) with the truth.

    Attributes: speeds_m_s (R,), seeds, derivatives and truth (R, 8) in the order
    H1..H4, A1..A4, reduced_velocity (R, 2) U/(nB) of heave and torsion, damping (R, 2),
    standard_error (R, 8) the Cramér-Rao standard errors of the output-error estimate (None
    for ``method="iv"`` or ``"ols"``), warnings (records left out).
    """

    names = _RIG_NAMES

    def __init__(self, handle: "_core.IdentifyHandle", warnings: List[str]):
        self._h = handle
        self.speeds_m_s: np.ndarray = handle.speeds_m_s
        self.seeds: List[int] = list(handle.seeds)
        self.derivatives: np.ndarray = handle.derivatives
        self.truth: np.ndarray = handle.truth
        self.reduced_velocity: np.ndarray = handle.reduced_velocity
        self.damping: np.ndarray = handle.damping
        self.standard_error: Optional[np.ndarray] = handle.standard_error
        self.warnings = warnings

    def to_dataframe(self):
        """One row per record: speed_m_s, seed, each derivative and its truth."""
        pd = _optional("pandas")
        d: Dict[str, Any] = {"speed_m_s": self.speeds_m_s, "seed": self.seeds}
        for k, n in enumerate(self.names):
            d[n] = self.derivatives[:, k]
            d[f"{n}_true"] = self.truth[:, k]
        return pd.DataFrame(d)

    def write(self, folder: Union[str, os.PathLike]) -> str:
        """Writes the files of ``spanwind identify`` into ``folder``; returns its table."""
        return self._h.write(os.fspath(folder))

    def __repr__(self) -> str:
        return f"<Identification of {len(self.seeds)} records>"


def identify(
    records: Sequence[Record],
    *,
    method: str = "output_error",
    shift_s: float = 0.0,
    samples: Optional[int] = None,
    band_hz: Optional[Tuple[float, float]] = None,
    decimate: int = 3,
) -> Identification:
    """H1*-H4*, A1*-A4* from rig records, as ``spanwind identify``.

    ``method``: ``"output_error"`` (default: the instrumental-variable estimate of Eq. 104-116
    refined to the maximum-likelihood fit of the model's noise-free response, which reaches the
    Cramér-Rao bound under white measurement noise; the identified.csv columns ``*_se`` carry
    that bound per record), ``"iv"`` (Eq. 115 alone, the thesis's method) or ``"ols"``
    (Eq. 111); then Eq. 110 and 100."""
    import warnings

    h, warns = _core.identify(
        [r._h for r in records],
        method,
        float(shift_s),
        None if samples is None else int(samples),
        None if band_hz is None else (float(band_hz[0]), float(band_hz[1])),
        int(decimate),
    )
    for w in warns:
        warnings.warn(w)
    return Identification(h, list(warns))
