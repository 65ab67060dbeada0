"""A backend's ``run_jobs`` when a job fails: the other workers are stopped at
once and their temporaries removed while the command still holds its folders."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from experiments_helpers import leave_temporary_or_fail

from experiments.execute.backends import open_backend


def test_a_failed_job_stops_the_others_and_removes_their_temporaries(tmp_path: Path) -> None:
    start = time.monotonic()
    with pytest.raises(RuntimeError, match="a job failed"), open_backend(2) as backend:
        backend.run_jobs(leave_temporary_or_fail,
                         [("write", str(tmp_path)), ("fail", str(tmp_path))], quiet=True,
                         writes_to=[tmp_path])
    assert list(tmp_path.iterdir()) == []
    assert time.monotonic() - start < 30  # the writer was stopped, not waited for
