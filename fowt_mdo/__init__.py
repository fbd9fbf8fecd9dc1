"""fowt_mdo: concept design of floating offshore wind platforms (Tracy 2007, reproduced and extended)."""

import logging
from pathlib import Path

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

# In the repository, components/ and recorders/ sit beside fowt_mdo/ and are installed as
# fowt_mdo.components and fowt_mdo.recorders. When Python imports fowt_mdo from a source
# checkout instead of site-packages (e.g. `python -m fowt_mdo.study.evaluate` run from the
# repository root, which puts the root first on sys.path), let the two subpackages resolve
# to those folders too.
_here = Path(__file__).resolve().parent
if not (_here / "components").is_dir() and (_here.parent / "components" / "__init__.py").is_file():
    __path__.append(str(_here.parent))  # noqa: F821 (the package's own __path__)
