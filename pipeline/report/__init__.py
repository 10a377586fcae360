"""Report stage: ``reports/<run>/index.html`` from the metrics files.

Every number on the page comes from ``results/<run>/metrics/*.json`` or a
Snakemake ``benchmark:`` file; this module only draws and lays out. Figures and
copied images go to ``reports/<run>/assets/``, so the folder works offline.
"""

from pipeline.report.build import run
from pipeline.report.figures import depth_to_colour, draw_baseline_sweep

__all__ = ["depth_to_colour", "draw_baseline_sweep", "run"]
