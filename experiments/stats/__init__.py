"""Statistics over seeds, knowing nothing of runs: intervals and the paired test
(``intervals``), the pre-registered family's verdicts (``verdicts``) and how many seeds a
comparison needs (``power``)."""
