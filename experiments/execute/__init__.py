"""Where runs execute: this process, local worker processes or a Dask cluster
(``executors``, ``lifeline``), the shared-prefix jobs (``jobs``, ``dask_jobs``) and resuming
into a folder (``resume``)."""
