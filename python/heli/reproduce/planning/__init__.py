"""The plan, the lowest layer of ``heli reproduce``: which runs it makes.

The paper's cases and the part each plays in the claims (:mod:`.cases`),
what a plan is made of (:mod:`.plan`: run sets, shared runs, horizons), the
run sets of every topic (:mod:`.variants`, :mod:`.signals`,
:mod:`.convergence`, :mod:`.lqr_pid`, :mod:`.design`, :mod:`.twin`,
:mod:`.wind`) and :func:`.assemble.plan`, which adds them in order. Nothing
here imports the layers above (running, judging, writing)."""
