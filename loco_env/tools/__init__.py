"""Scripts that are not the library: golden trajectories, validation report, perf harness,
soak, demo and figures.  Each runs as ``python -m loco_env.tools.<name>``; the library
(``loco_env``) never imports from here."""
