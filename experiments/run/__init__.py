"""One run in memory: its records (``records``, the leaf the others share), the trial log,
per-set metrics, the BN's samples, the runner (trials, the improvement, forking), which trials
to record, and a frozen policy over fresh episodes (``evaluation``)."""
