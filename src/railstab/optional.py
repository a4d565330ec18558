"""Optional dependencies, imported where used, with a message saying how to install them.

pandas (and pyarrow) are the optional extra ``railstab[data]``: the models and the
command line work without them; only DataFrames and Parquet files need them.
"""

from __future__ import annotations


def require_pandas():
    """The ``pandas`` module; without it an ImportError that says how to get it."""
    try:
        import pandas
    except ImportError:
        raise ImportError("DataFrames need pandas, the optional extra railstab[data]: "
                          "pip install 'railstab[data]' (without it the results are there as numpy "
                          "arrays, e.g. LinearResponse.columns())") from None
    return pandas
