"""Runs on disk: the run folder (``rundir``, ``rundata``), its strength tables, its
manifest, the code fingerprint it is keyed by (``provenance``), and the output folder a
command holds (``workspace``)."""
