"""Scripts that need the library alone: golden trajectories, soak, order, kernel parts, mutations,
the drive report, the suspension fit, demo and figures.  Each runs as ``python -m
loco_env.tools.<name>``; they never import ``baselines``, ``agents``, ``train.py`` or the top-level
``tools`` (the validation report and the perf harness, which do), and the rest of the library
never imports from here."""
