"""Scripts that stand above the library and use the baselines or the training stack: the
validation report (``python -m tools.validation``) and the performance harness
(``python -m tools.perf``).  Run them from the repository root (like ``train.py``); nothing in
``loco_env``, ``baselines`` or ``agents`` imports from here.  Tools that need the library alone
live in ``loco_env.tools``."""
