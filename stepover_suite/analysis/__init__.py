"""Result tables to numbers, figures and reports: per-repeat statistics (`tables`),
the paper's figures (`figures`) and REPORT.md (`report`). Reads tables only: it runs
no task and no controller."""
