"""Reports from run folders: the tables beside the paper's, the figures, the family
section, report.md and report.html, and the report's videos."""
