"""Running a plan, the second layer of ``heli reproduce``: every distinct run
through the Rust batch rollout (:mod:`.runner`), each reduced as it ends to
its metrics and the trajectory measures the claims need (:mod:`.measures`),
and kept in a :class:`.store.Store`, which hands each case of a run set to
the judging as an :class:`.store.Entry`. Imports only the plan below it."""
