"""``python -m tools.validation``."""
from . import main

main()
