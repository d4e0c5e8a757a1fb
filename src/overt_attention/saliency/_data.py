"""Where the saliency models find their data files (the learned AIM basis)."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional, Union

_PACKAGE_DIR = Path(__file__).resolve().parent.parent
"""``src/overt_attention`` in a checkout, ``site-packages/overt_attention`` when installed."""


def _candidates() -> List[Path]:
    return [
        _PACKAGE_DIR / "data",  # package data, if the package is built with its data folder
        _PACKAGE_DIR.parent.parent / "data",  # <repo>/data next to src/ in a checkout
    ]


def data_path(filename: Optional[str] = None, *, data_dir: Union[str, Path, None] = None) -> Path:
    """The data folder (or a file in it): ``data_dir`` if given, else the first existing candidate.

    Looks in ``overt_attention/data/`` (installed package data) and then ``<repo>/data/`` next to
    ``src/``. A file that exists in none of them is reported with every place searched.

    Args:
        filename: a file inside the data folder, or None for the folder itself.
        data_dir: explicit folder, overriding the search.

    Raises:
        FileNotFoundError: if no candidate folder (or no candidate file) exists.
    """
    dirs = [Path(data_dir)] if data_dir is not None else _candidates()
    for d in dirs:
        target = d / filename if filename else d
        if target.exists():
            return target
    looked = ", ".join(str(d / filename) if filename else str(d) for d in dirs)
    raise FileNotFoundError(f"data {'file ' + repr(filename) if filename else 'folder'} not found; looked in: {looked}")
