"""Reading tables: CSV, Parquet and Arrow files and data frames into label-coded columns
(:mod:`.read`), and the loading pipeline behind ``DecisionTable.from_file`` (:mod:`.load`)."""

from roughnav.roughsets.io.load import (
    Completed,
    FittedCuts,
    LoadedColumns,
    MissingReport,
    complete_columns,
    fit_cuts,
    load_columns,
    select_columns,
)
from roughnav.roughsets.io.read import (
    DEFAULT_NA,
    LABEL_MODES,
    MAX_BYTES,
    PY_TEXTS_MAX,
    WIDE_COLUMNS,
    Column,
    Numbers,
    Source,
    encode,
    frame_source,
    numbers,
    python_column,
    read_source,
)

__all__ = [
    "DEFAULT_NA",
    "LABEL_MODES",
    "MAX_BYTES",
    "PY_TEXTS_MAX",
    "WIDE_COLUMNS",
    "Column",
    "Completed",
    "FittedCuts",
    "LoadedColumns",
    "MissingReport",
    "Numbers",
    "Source",
    "complete_columns",
    "encode",
    "fit_cuts",
    "frame_source",
    "load_columns",
    "numbers",
    "python_column",
    "read_source",
    "select_columns",
]
