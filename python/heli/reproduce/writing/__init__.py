"""The writing, the top layer of ``heli reproduce`` below the pipeline: the
files of one run, from what the judging found (:class:`..judging.outcome.Outcome`):
REPORT.md (:mod:`.report`, with a section per topic), the metrics tables,
networks.md, the figures and run.toml. Nothing here decides a verdict."""
