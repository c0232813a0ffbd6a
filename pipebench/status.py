"""The status words of the result contract, one set for every solver, table and figure.

A run's result.nc carries one of RUN_STATUSES; tables add the words for runs without a result of
their own (not_run, not_available) or with one that no longer holds (stale).
"""

OK = "ok"
FAILED = "failed"
UNSTABLE = "unstable"
OVER_BUDGET = "over_budget"      # the wall-time budget ended the run before it was done
NOT_RUN = "not_run"              # the solver exists; solvers_to_run left it out
NOT_AVAILABLE = "not_available"  # no adapter for the solver yet
STALE = "stale"                  # a result written under an older contract or config

STATUSES = (OK, FAILED, UNSTABLE, OVER_BUDGET, NOT_RUN, NOT_AVAILABLE, STALE)
RUN_STATUSES = (OK, FAILED, UNSTABLE, OVER_BUDGET)
# results written before the words were one set say `timeout` for over_budget
LEGACY = {"timeout": OVER_BUDGET}
