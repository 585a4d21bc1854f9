import sys
from pathlib import Path

# the small recording of tests/evaluate, and this folder's browser helpers
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "evaluate"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
