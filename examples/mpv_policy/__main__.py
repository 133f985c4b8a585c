"""python -m examples.mpv_policy: the MPV policy ablation (see train.py)."""

import sys

from .train import main

main(sys.argv[1:])
