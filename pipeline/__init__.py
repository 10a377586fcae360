"""colony: multi-robot cooperative-stereo mapping with physically rendered ground truth.

Each stage is a subpackage exposing ``run(cfg, ...)``; ``pipeline.cli`` is the
``colony`` command, ``pipeline.conventions`` owns frames and camera models.
"""

import logging

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())
