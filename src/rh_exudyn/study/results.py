"""The results table of a batch (``results.csv``): its columns, their names and units.

This module is the one owner of the ``results.csv`` format (format 2): the column
names, how a row is written, how the file is read back for a fit or checked for a
resume, and which names a study may not give its factors because a column has them.

Names (one word per concept):

- *coded* value: a factor's level in the design, -1 at ``low``, +1 at ``high``;
- *natural* value: the same level in SI (:meth:`Factor.natural`);
- *display* value: the natural value in the unit the study file wrote (``N/mm``, ``%``),
  :meth:`Factor.display`; its column carries that unit in its name (``x2_N_per_mm``);
- *noise level*: the name of a level of the noise factor (``kerb_2front``, ``gvm``);
  its coded value (-1, +1) is the column ``coded_<noise>``.
"""

from __future__ import annotations

#: Version of the results.csv column layout written by this package.
RESULTS_FORMAT = 2
RESULTS_FILE = "results.csv"
MANIFEST_FILE = "manifest.json"
LOCK_FILE = "results.lock"

RUN_ID = "run_id"
STD_ORDER = "std_order"
STATUS = "status"
ERROR = "error"
WALL_TIME = "wall_time"
#: Prefix of coded columns (``coded_x2``, ``coded_ballast``).
CODED_PREFIX = "coded_"
#: Default response: the concurrent ride and handling objective (0-10).
RESPONSE = "f_optimisation"
STATUS_OK = "ok"
STATUS_FAILED = "failed"

#: Columns every results.csv has whatever the study: bookkeeping and the three objectives.
#: A study's factor or noise name must not be one of these (nor start with ``coded_``).
RESERVED_COLUMNS = frozenset({RUN_ID, STD_ORDER, STATUS, ERROR, WALL_TIME,
                              "f_optimisation", "f_ride", "f_handling"})
