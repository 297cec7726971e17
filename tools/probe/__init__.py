"""Probe heli as a careless user and an attacker would: bad configurations,
bad, damaged, special, huge and hostile files, writes that fail, tampered
checkpoints, signals and kills, a Quanser card whose writes fail, the command
line and the API misused. Prints one Markdown table (and writes it to ``--out``), then
every try that was not clean, with its input and traceback.

    python -m tools.probe [--quick] [--out probe.md] [--seed 0] [--only FAMILY]

Seeded (``--seed``; every family draws from its own ``random.Random``),
bounded (a time budget per try; about 5 minutes in all on the shared 2-core
VM; ``--quick`` runs about a tenth of the tries). Nothing here changes heli:
it only calls the public API and the command line, in temporary directories
(and, as root, two small tmpfs mounts it removes).

Outcome of a try (the columns of the table)
-------------------------------------------
clean
    a ``heli.HeliError`` whose message names the field (``ConfigError.field``
    in the message) or the file; or a correct outcome: an ok run whose metrics
    and trajectories are finite, a run reported diverged with its reason, a
    corrupted file that loads only where the corruption missed the data (the
    loaded content is compared with the original), a stop that left the
    machine safe.
wrong-silent
    succeeded but wrong: a damaged file loaded as if intact with other
    content, an ok run with non-finite metrics, a scenario or result that
    does not round-trip through its file, motors live (not 0 V and disabled)
    after a stop, a failed safe stop not reported (or a successful one
    reported failed), a file written outside the output directory, an
    existing file changed by a refused command.
crash
    any other exception (including a HeliError that names neither the field
    nor the file, and a Rust panic), or a process killed by a signal we did
    not send, or a wrong exit status with a traceback.
hang
    over the try's time budget (the worker or subprocess is killed).
data lost
    a log, sweep or result unreadable, or missing completed work, beyond
    what the docs promise: a ``kill -9`` of ``heli run`` losing more than the
    log's flush interval (docs/realtime.md: 0.1 s; we allow 0.05 s of
    measurement slack for the start-up and a stalled VM), a log missing rows
    after a graceful stop, a corrupted log losing frames *before* the first
    damaged byte, sweep chunks saved before a kill that are gone afterwards,
    a ``--resume`` that cannot finish, a saved valid scenario or result that
    does not load.

The families
------------
Each has its module, whose docstring says what it does and what is clean:

- :mod:`.config`: "config fuzz" (random override sets on seven presets,
  simulated when valid, round-tripped through their files) and "random TOML"
  (files for ``heli.load_scenario``);
- :mod:`.corrupted`: "corrupted result / log / sweep" (truncated, flipped,
  zeroed, appended to);
- :mod:`.paths`: "output paths" (unsafe names for ``heli simulate --out``,
  ``heli run --log EXISTING`` with bad options);
- :mod:`.signals`: "heli run SIGINT / SIGTERM / SIGKILL";
- :mod:`.sweep_kill`: "heli sweep SIGKILL + --resume";
- :mod:`.quanser`: "Quanser double, failing writes";
- :mod:`.special`: "special and huge input files" (FIFO, /dev/zero, deep
  nesting, long integers, .npz shape bombs, zip bombs, 6 GB stores);
- :mod:`.hostile`: "crafted result / log / sweep" (valid structure, hostile
  content);
- :mod:`.writes`: "write failures" (full, read-only, EFBIG, bad and device
  paths, for every writer);
- :mod:`.tamper`: "tampered checkpoint + --resume" and "two sweeps on one
  checkpoint";
- :mod:`.cli_misuse`: "CLI misuse" (pipes closed early, bad options,
  preset/file ambiguity, log export over a log, bad scheduler addresses,
  start-up refusals that must leave no log, warnings as one line);
- :mod:`.misuse`: "API misuse" (every array-like and every wrong kind of
  value for the real-time classes, sweep flags, seeds and executors that
  return garbage, runs that diverge at once, a tiny observer ``h0``).

The pool (:mod:`.pool`) runs the in-process families in two spawned workers,
so a crash or a hang costs one worker, never the probe; the runner
(:mod:`.runner`) makes the originals and runs the families; :mod:`.table`
renders the report.
"""
