"""The bottom layer: what any command needs and that knows nothing of runs: atomic files,
the folder lock, interrupts, progress, tables as text."""
