"""Evaluate stage: score a stage's outputs against ground truth.

``colony evaluate --config F --stage S`` writes ``results/<run>/metrics/<S>.json``:
flat numbers first, arrays for the report's plots beside them. The report
reads only these files; nothing here draws.
"""

from pipeline.evaluate.stage import (
    STAGES,
    run,
)

__all__ = [
    "STAGES",
    "run",
]
