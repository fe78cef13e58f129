"""pytest root configuration: make the project's Python packages importable."""
import sys
from pathlib import Path

TOP = Path(__file__).resolve().parent
for p in (TOP, TOP / "tools"):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))
