"""The judging, the third layer of ``heli reproduce``: the paper's claims
applied to the numbers the runs left (:mod:`.claims`, by the thresholds of
:mod:`.rules`), the claims of each topic beyond the paper (:mod:`.lqr_pid`,
:mod:`.twin`, :mod:`.wind`), the design space's counts, the order check, the
inert networks, and the :class:`.outcome.Outcome` that gathers the findings
for the writing. Imports only the plan and the runs below it."""
