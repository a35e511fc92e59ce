"""Recording wing (above the backends): what a session leaves on disk, and reading it back.

MCAP recordings of the glove and tactile streams (``record``, ``read``, ``resample``,
``segments``; their streams are :class:`gist.sync.Stream` columns, resampled by
:func:`gist.sync.resample`), raw glove CSV/NPZ files (``glove_files``), what a glove emulator
replays (``glove_replay``), saved trials and state recordings (``trials``, ``npz_files``),
action gist files (``gist_files``) and charts of trials (``plots``).
"""
