"""HDF5 case recorder, case reader, resume support and the records' extra groups (installed as
fowt_mdo.recorders)."""

from fowt_mdo.recorders.extras import read_group, write_group
from fowt_mdo.recorders.hdf5_recorder import HDF5Recorder
from fowt_mdo.recorders.reader import RunRecord, iter_cases, read_metadata, read_run
from fowt_mdo.recorders.resume import RunLock, RunLockedError, check_same_problem, load_checkpoint
from fowt_mdo.recorders.schema import RecordError

__all__ = ["HDF5Recorder", "RecordError", "RunLock", "RunLockedError", "RunRecord",
           "check_same_problem", "iter_cases", "load_checkpoint", "read_group", "read_metadata",
           "read_run", "write_group"]
