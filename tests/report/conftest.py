import sys
from pathlib import Path

# the small recording of tests/evaluate
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "evaluate"))
