"""``python -m loco_env.tools.validation``."""
from . import main

main()
