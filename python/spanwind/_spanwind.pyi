"""Type stubs of the compiled core (pyo3). The public API is the package `spanwind`; these are
its building blocks, documented in python/src/lib.rs."""

from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

ProgressCallback = Optional[Callable[[str, int, int], object]]

class SpanwindError(ValueError):
    """Bad input, with the file (or array), the field, the value and what was expected."""

class CaseHandle:
    title: str
    path: str
    node_ids: npt.NDArray[np.int64]
    node_xyz_m: npt.NDArray[np.float64]
    mode_shapes: npt.NDArray[np.float64]
    frequencies_hz: npt.NDArray[np.float64]
    damping_ratios: npt.NDArray[np.float64]
    wind_speeds_m_s: npt.NDArray[np.float64]
    output_node_ids: npt.NDArray[np.int64]
    def warnings(self) -> List[str]: ...
    def with_speeds(self, speeds_m_s: Sequence[float]) -> CaseHandle: ...
    def flutter(
        self, pk_step_m_s: float, pk_only: bool, progress: ProgressCallback = None
    ) -> Tuple[str, str]: ...
    def sweep(
        self,
        dense: bool = False,
        grid_refine: float = 1.0,
        max_memory_gib: float = 8.0,
        progress: ProgressCallback = None,
    ) -> SweepHandle: ...
    def synth(
        self,
        speed_m_s: float,
        duration_s: float,
        dt_s: float,
        seed: int,
        dense: bool = False,
        progress: ProgressCallback = None,
        max_memory_gib: float = 8.0,
    ) -> Tuple[Dict[str, object], FieldHandle]: ...
    def verify(
        self,
        buffeting_speeds_m_s: Sequence[float],
        flutter: bool,
        vortex: bool,
        vortex_speeds_m_s: Optional[Sequence[float]],
        seeds: Optional[int],
        record_s: float,
        dt_s: float,
        vortex_record_s: float,
        progress: ProgressCallback = None,
        resolve: Optional[float] = None,
        judged_dofs: Optional[Sequence[str]] = None,
        max_minutes: float = 120.0,
    ) -> VerifyHandle: ...

class FieldHandle:
    def write(self, path: str, format: str) -> None: ...
    def write_plots(self, dir: str) -> None: ...

class SweepHandle:
    speeds_m_s: npt.NDArray[np.float64]
    stable: List[bool]
    output_node_ids: npt.NDArray[np.int64]
    upcrossing_hz: npt.NDArray[np.float64]
    static_response: npt.NDArray[np.float64]
    static_node_ids: List[int]
    modal_rms: npt.NDArray[np.float64]
    dof_names: List[str]
    def summary_json(self) -> str: ...
    def write(self, out: str) -> None: ...
    def warnings(self) -> List[str]: ...
    def stats(self, what: str) -> npt.NDArray[np.float64]: ...
    def modes(
        self,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def spectra(self, i: int) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def modal_correlation(self, i: int) -> npt.NDArray[np.float64]: ...
    def mechanisms(self, what: str) -> npt.NDArray[np.float64]: ...

class VerifyHandle:
    passed: bool
    def json(self) -> str: ...
    def write(self, out: str) -> None: ...

class RecordHandle:
    speed_m_s: float
    seed: int
    dt_s: float
    samples: npt.NDArray[np.float64]
    def meta_json(self) -> str: ...
    def to_csv(self) -> str: ...

class IdentifyHandle:
    speeds_m_s: npt.NDArray[np.float64]
    seeds: List[int]
    derivatives: npt.NDArray[np.float64]
    truth: npt.NDArray[np.float64]
    reduced_velocity: npt.NDArray[np.float64]
    damping: npt.NDArray[np.float64]
    standard_error: Optional[npt.NDArray[np.float64]]
    names: List[str]
    def json(self) -> str: ...
    def write(self, dir: str) -> str: ...

def load_case(path: str) -> CaseHandle: ...
def case_from_json(
    json: str, name: str, tables: Dict[str, Tuple[List[str], npt.NDArray[np.float64]]]
) -> CaseHandle: ...
def read_record(path: str) -> RecordHandle: ...
def rig(
    rig_file: str,
    speeds_m_s: Sequence[float],
    repeats: int,
    record_s: float,
    seed: int,
    simulator: str,
    progress: ProgressCallback = None,
) -> Tuple[List[RecordHandle], List[float]]: ...
def identify(
    records: Sequence[RecordHandle],
    method: str,
    shift_s: float,
    samples: Optional[int],
    band_hz: Optional[Tuple[float, float]],
    decimate: int,
) -> Tuple[IdentifyHandle, List[str]]: ...
