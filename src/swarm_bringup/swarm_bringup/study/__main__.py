"""python -m swarm_bringup.study: the study command."""
import sys

from . import main

sys.exit(main())
