# ruff: noqa: E501  (a table: one command line a row reads better than one wrapped over five)
"""Issue 29's table: every class of bad input ends in exit 2 and one line naming what is wrong.

Each row is a command line as a user types it, with ``{F}`` the session's folder of input files
(conftest.py) and ``{T}`` the row's own folder. A bad-input row asserts: exit code 2 (3 for a
link fault), no "Traceback" on stderr, exactly one line on stderr, under 300 characters, that
contains every pattern of ``must`` (case-insensitive regular expressions: the file or option,
and the offending value). A row that names files in ``keep`` copies them into ``{T}`` first and
asserts their bytes (or a folder's every file) are identical after: a refused command destroys
nothing. Good baselines must still exit 0.

``area`` routes a failing row to whoever owns the code: loaders (file readers, the gist, record
and export commands), learn (learn and refine), safety (hand specs, the safety filter),
backends (URL options, the emulators and servers), cli (``handio.cli``: main, sim, play, demo).

Rows run in-process through :func:`handio.cli.main` (fast); rows with ``sub=True`` run the
installed ``handio`` script in a subprocess with a time limit: the end-to-end proof, and the
way to run rows that would hang if the bad value were wrongly accepted.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from handio.cli import main

HANDIO = Path(sys.executable).parent / "handio"
SUB_TIMEOUT_S = 30
"""Seconds a subprocess row may run (``SLOW_TIMEOUT_S`` for a slow row: a learning run)."""
SLOW_TIMEOUT_S = 180
MAX_LINE = 300
LEARN = ("learn", "cylinder_rotation", "--budget", "2", "--workers", "1")
"""A learning run that ends within seconds if a bad value is wrongly accepted."""
REFINE = (
    "refine",
    "{F}/plan.yaml",
    "--hand",
    "mujoco://cylinder",
    "--teacher",
    "oracle",
    "--task",
    "cylinder_rotation",
    "--max-trials",
    "1",
)
NO_GLOVE = "cyberglove:///nonexistent/ttyUSB9"
UNWRITABLE = "/proc/sys"
"""A folder no one may write to, root included (a read-only mount in a container)."""
UNWRITABLE_OK = os.path.isdir(UNWRITABLE) and not os.access(UNWRITABLE, os.W_OK)


@dataclass(frozen=True)
class Row:
    """One command line and what it must do."""

    id: str
    area: str
    argv: tuple[str, ...]
    must: tuple[str, ...] = ()
    code: int = 2
    keep: tuple[str, ...] = ()
    sub: bool = False
    slow: bool = False
    warnings_ok: bool = False
    creates: tuple[str, ...] = ()
    needs_unwritable: bool = False


def row(area: str, id: str, *argv: str, must: tuple[str, ...] | str = (), **kw: object) -> Row:
    """A table row; ``must`` may be one pattern."""
    return Row(id=f"{area}-{id}", area=area, argv=argv, must=(must,) if isinstance(must, str) else must, **kw)


FOLDER = r"folder|director"
UTF8 = r"utf-?8"

# fmt: off
BAD = [
    # -- a folder or non-UTF-8 bytes where a file is expected, in every loader -----------------------
    row("loaders", "sim-plan-folder", "sim", "cylinder", "--play", "{F}/plan_folder.yaml", must=(r"plan_folder\.yaml", FOLDER)),
    row("loaders", "sim-plan-latin1", "sim", "cylinder", "--play", "{F}/latin1.yaml", must=(r"latin1\.yaml", UTF8)),
    row("loaders", "sim-plan-missing", "sim", "cylinder", "--play", "{F}/nope.yaml", must=(r"nope\.yaml", r"not exist|no such|missing")),
    row("loaders", "extract-rec-folder", "gist", "extract", "{F}/rec_folder.csv", must=(r"rec_folder\.csv", FOLDER)),
    row("loaders", "extract-rec-latin1", "gist", "extract", "{F}/latin1.csv", must=(r"latin1\.csv", UTF8)),
    row("loaders", "extract-rec-missing", "gist", "extract", "{F}/nope.csv", must=(r"nope\.csv", r"not exist|no such|missing")),
    row("loaders", "extract-layout-folder", "gist", "extract", "{F}/rec.csv", "--glove", "{F}/layout_folder.yaml", must=(r"layout_folder\.yaml", FOLDER)),
    row("loaders", "extract-layout-latin1", "gist", "extract", "{F}/rec.csv", "--glove", "{F}/latin1_layout.yaml", must=(r"latin1_layout\.yaml", UTF8)),
    row("loaders", "extract-mcap-folder", "gist", "extract", "{F}/mcap_folder.mcap", must=(r"mcap_folder\.mcap", FOLDER)),
    row("loaders", "segment-tactile-folder", "gist", "segment", "{F}/rec.csv", "--tactile", "{F}/rec_folder.csv", must=(r"rec_folder\.csv", FOLDER)),
    row("loaders", "segment-tactile-latin1", "gist", "segment", "{F}/rec.csv", "--tactile", "{F}/latin1.csv", must=(r"latin1\.csv", UTF8)),
    row("loaders", "check-trial-folder", "gist", "check", "{F}/trial_folder.npz", "--task", "cylinder_rotation", must=(r"trial_folder\.npz", FOLDER)),
    row("loaders", "check-task-folder", "gist", "check", "{F}/trial.npz", "--task", "{F}/task_folder.yaml", must=(r"task_folder\.yaml", FOLDER)),
    row("loaders", "check-task-latin1", "gist", "check", "{F}/trial.npz", "--task", "{F}/latin1_task.yaml", must=(r"latin1_task\.yaml", UTF8)),
    row("loaders", "state-action-folder", "gist", "state", "{F}/state.npz", "--action", "{F}/gist_folder.json", "--out", "{T}/s.yaml", must=(r"gist_folder\.json", FOLDER)),
    row("loaders", "state-action-latin1", "gist", "state", "{F}/state.npz", "--action", "{F}/latin1.json", "--out", "{T}/s.yaml", must=(r"latin1\.json", UTF8)),
    row("loaders", "play-spec-folder", "play", "{F}/plan.yaml", "--hand", "shadow-can://?hand={F}/plan_folder.yaml", must=(r"plan_folder\.yaml", FOLDER)),
    row("loaders", "play-spec-latin1", "play", "{F}/plan.yaml", "--hand", "shadow-can://?hand={F}/latin1.yaml", must=(r"latin1\.yaml", UTF8)),
    row("loaders", "play-name-map-folder", "play", "{F}/plan.yaml", "--hand", "mujoco://cylinder?map={F}/plan_folder.yaml", must=(r"plan_folder\.yaml", FOLDER)),
    row("loaders", "play-name-map-latin1", "play", "{F}/plan.yaml", "--hand", "mujoco://cylinder?map={F}/latin1.yaml", must=(r"latin1\.yaml", UTF8)),
    row("loaders", "emulator-source-folder", "glove-emulator", "--source", "{F}/rec_folder.csv", "--duration", "1", must=(r"rec_folder\.csv", FOLDER), sub=True),
    row("learn", "demo-folder", *LEARN, "--demo", "{F}/rec_folder.csv", "--out", "{T}/run", must=(r"rec_folder\.csv", FOLDER)),
    row("learn", "demo-latin1", *LEARN, "--demo", "{F}/latin1.csv", "--out", "{T}/run", must=(r"latin1\.csv", UTF8)),
    row("learn", "start-latin1", *LEARN, "--start", "{F}/latin1.yaml", "--out", "{T}/run", must=(r"latin1\.yaml", UTF8)),
    row("learn", "refine-plan-folder", "refine", "{F}/plan_folder.yaml", "--hand", "mujoco://cylinder", "--session", "{T}/s", must=(r"plan_folder\.yaml", FOLDER)),
    # -- truncated or foreign MCAP files ---------------------------------------------------------
    row("loaders", "extract-mcap-head", "gist", "extract", "{F}/mcap_head.mcap", must=r"mcap_head\.mcap"),
    row("loaders", "extract-mcap-cut", "gist", "extract", "{F}/mcap_cut.mcap", must=r"mcap_cut\.mcap"),
    row("loaders", "extract-mcap-zstd", "gist", "extract", "{F}/mcap_zstd.mcap", must=r"mcap_zstd\.mcap", sub=True),
    row("loaders", "extract-mcap-foreign", "gist", "extract", "{F}/mcap_foreign.mcap", must=r"mcap_foreign\.mcap"),
    row("loaders", "extract-mcap-noraw", "gist", "extract", "{F}/mcap_noraw.mcap", must=(r"mcap_noraw\.mcap", r"raw")),
    row("loaders", "export-mcap-head", "export", "{F}/mcap_head.mcap", "--out", "{T}/o.csv", must=r"mcap_head\.mcap"),
    row("loaders", "export-mcap-cut", "export", "{F}/mcap_cut.mcap", "--out", "{T}/o.csv", must=r"mcap_cut\.mcap"),
    row("loaders", "export-mcap-zstd", "export", "{F}/mcap_zstd.mcap", "--out", "{T}/o.csv", must=r"mcap_zstd\.mcap"),
    row("loaders", "export-mcap-foreign", "export", "{F}/mcap_foreign.mcap", "--out", "{T}/o.csv", must=r"mcap_foreign\.mcap"),
    row("loaders", "export-mcap-noraw", "export", "{F}/mcap_noraw.mcap", "--out", "{T}/o.csv", must=(r"mcap_noraw\.mcap", r"raw")),
    row("loaders", "export-not-mcap", "export", "{F}/mcap_png.mcap", "--out", "{T}/o.csv", must=(r"mcap_png\.mcap", r"mcap")),
    row("loaders", "export-mcap-folder", "export", "{F}/mcap_folder.mcap", "--out", "{T}/o.csv", must=(r"mcap_folder\.mcap", FOLDER)),
    # -- an MCAP glove stream the CSV reader would refuse ----------------------------------------
    row("loaders", "extract-mcap-1e308", "gist", "extract", "{F}/mcap_huge.mcap", must=(r"mcap_huge\.mcap", r"1(\.0)?e\+?308")),
    row("loaders", "extract-mcap-time-back", "gist", "extract", "{F}/mcap_back.mcap", must=(r"mcap_back\.mcap", r"time")),
    # -- every bad gist file given to learn --gist -------------------------------------------------
    row("learn", "gist-missing", *LEARN, "--gist", "{F}/nope.json", "--out", "{T}/run", must=(r"nope\.json", r"not exist|no such|missing")),
    row("learn", "gist-folder", *LEARN, "--gist", "{F}/gist_folder.json", "--out", "{T}/run", must=(r"gist_folder\.json", FOLDER)),
    row("learn", "gist-latin1", *LEARN, "--gist", "{F}/latin1.json", "--out", "{T}/run", must=(r"latin1\.json", UTF8)),
    row("learn", "gist-empty", *LEARN, "--gist", "{F}/gist_empty.json", "--out", "{T}/run", must=r"gist_empty\.json"),
    row("learn", "gist-truncated", *LEARN, "--gist", "{F}/gist_truncated.json", "--out", "{T}/run", must=r"gist_truncated\.json"),
    row("learn", "gist-braces", *LEARN, "--gist", "{F}/gist_braces.json", "--out", "{T}/run", must=r"gist_braces\.json"),
    row("learn", "gist-n-frames-0", *LEARN, "--gist", "{F}/gist_frames0.json", "--out", "{T}/run", must=(r"gist_frames0\.json", r"n_frames", r"\b0\b")),
    row("learn", "gist-nan-delta", *LEARN, "--gist", "{F}/gist_nan.json", "--out", "{T}/run", must=(r"gist_nan\.json", r"nan")),
    row("loaders", "state-action-empty", "gist", "state", "{F}/state.npz", "--action", "{F}/gist_empty.json", "--out", "{T}/s.yaml", must=r"gist_empty\.json"),
    row("loaders", "state-action-n-frames-0", "gist", "state", "{F}/state.npz", "--action", "{F}/gist_frames0.json", "--out", "{T}/s.yaml", must=(r"gist_frames0\.json", r"n_frames")),
    # -- bad numeric options ---------------------------------------------------------------------
    row("learn", "budget-0", *LEARN[:2], "--budget", "0", "--workers", "1", "--out", "{T}/run", must=(r"--budget", r"'0'|\b0\b"), sub=True),
    row("learn", "budget-neg", *LEARN[:2], "--budget", "-5", "--workers", "1", "--out", "{T}/run", must=(r"--budget", r"-5")),
    row("learn", "workers-0", *LEARN[:4], "--workers", "0", "--out", "{T}/run", must=(r"--workers", r"'0'|\b0\b")),
    row("learn", "workers-neg", *LEARN[:4], "--workers", "-2", "--out", "{T}/run", must=(r"--workers", r"-2")),
    row("learn", "frames-neg", *LEARN, "--frames", "-5", "--out", "{T}/run", must=(r"--frames", r"-5")),
    row("learn", "frames-0", *LEARN, "--frames", "0", "--out", "{T}/run", must=(r"--frames", r"'0'|\b0\b")),
    row("learn", "sigma-0", *LEARN, "--demo", "{F}/rec.csv", "--sigma", "0", "--out", "{T}/run", must=(r"--sigma", r"'0'|\b0\b")),
    row("learn", "sigma-neg", *LEARN, "--demo", "{F}/rec.csv", "--sigma", "-1", "--out", "{T}/run", must=(r"--sigma", r"-1")),
    row("learn", "sigma-nan", *LEARN, "--demo", "{F}/rec.csv", "--sigma", "nan", "--out", "{T}/run", must=(r"--sigma", r"nan")),
    row("learn", "sigma-inf", *LEARN, "--demo", "{F}/rec.csv", "--sigma", "inf", "--out", "{T}/run", must=(r"--sigma", r"inf")),
    row("learn", "refine-error-rate-5", *REFINE, "--error-rate", "5", "--session", "{T}/s", must=(r"--error-rate", r"\b5\b")),
    row("learn", "refine-max-trials-neg", *REFINE, "--max-trials", "-1", "--session", "{T}/s", must=(r"--max-trials", r"-1")),
    row("loaders", "extract-sigma-0", "gist", "extract", "{F}/rec.csv", "--sigma", "0", must=(r"--sigma", r"'0'|\b0\b")),
    row("loaders", "extract-sigma-nan", "gist", "extract", "{F}/rec.csv", "--sigma", "nan", must=(r"--sigma", r"nan")),
    row("loaders", "export-rate-1e9", "export", "{F}/mcap_short.mcap", "--rate", "1e9", "--out", "{T}/o.csv", must=(r"--rate", r"1e\+?0?9|1000000000")),
    row("loaders", "export-rate-0", "export", "{F}/rec.mcap", "--rate", "0", "--out", "{T}/o.csv", must=(r"--rate", r"'0'|\b0\b")),
    row("loaders", "record-duration-neg", "record", "--glove", NO_GLOVE, "--out", "{T}/r.mcap", "--duration", "-5", must=(r"--duration", r"-5")),
    row("loaders", "record-duration-nan", "record", "--glove", NO_GLOVE, "--out", "{T}/r.mcap", "--duration", "nan", must=(r"--duration", r"nan")),
    row("backends", "emulator-duration-neg", "glove-emulator", "--duration", "-5", must=(r"--duration", r"-5"), sub=True),
    # -- --out, --json, --plot, --session at a file, a missing folder, an unwritable place ---------
    row("learn", "out-is-file", *LEARN, "--out", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--out", r"plan\.yaml")),
    row("learn", "refine-session-is-file", *REFINE, "--session", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--session", r"plan\.yaml")),
    row("learn", "refine-out-missing-folder", *REFINE, "--session", "{T}/s", "--out", "{T}/missing/r.yaml", must=(r"--out", r"missing")),
    row("learn", "refine-out-unwritable", *REFINE, "--session", "{T}/s", "--out", f"{UNWRITABLE}/r.yaml", must=(r"--out", UNWRITABLE), needs_unwritable=True),
    row("loaders", "extract-json-missing-folder", "gist", "extract", "{F}/rec.csv", "--json", "{T}/missing/g.json", must=(r"--json", r"missing")),
    row("loaders", "extract-json-unwritable", "gist", "extract", "{F}/rec.csv", "--json", f"{UNWRITABLE}/g.json", must=(r"--json", UNWRITABLE), needs_unwritable=True),
    row("loaders", "extract-plot-folder", "gist", "extract", "{F}/rec.csv", "--plot", "{F}/out_folder", must=(r"--plot", r"out_folder")),
    row("loaders", "check-json-missing-folder", "gist", "check", "{F}/trial.npz", "--task", "cylinder_rotation", "--json", "{T}/missing/c.json", must=(r"--json", r"missing")),
    row("loaders", "state-out-missing-folder", "gist", "state", "{F}/state.npz", "--action", "{F}/gist.json", "--out", "{T}/missing/s.yaml", must=(r"--out", r"missing")),
    row("loaders", "export-out-missing-folder", "export", "{F}/rec.mcap", "--out", "{T}/missing/o.csv", must=(r"--out", r"missing")),
    row("loaders", "export-out-folder", "export", "{F}/rec.mcap", "--out", "{F}/out_folder", must=(r"--out", r"out_folder")),
    row("loaders", "record-out-folder", "record", "--glove", NO_GLOVE, "--out", "{F}/out_folder", "--duration", "1", must=(r"--out", r"out_folder")),
    row("loaders", "record-out-missing-folder", "record", "--glove", NO_GLOVE, "--out", "{T}/missing/r.mcap", "--duration", "1", must=(r"--out", r"missing")),
    row("loaders", "synth-out-is-file", "gist", "synth", "screw_cap", "--out", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--out", r"plan\.yaml")),
    # -- an output that is the command's own input: refused, input byte-identical ----------------
    row("loaders", "export-out-is-input", "export", "{T}/rec.mcap", "--out", "{T}/rec.mcap", keep=("rec.mcap",), must=(r"--out", r"rec\.mcap")),
    row("loaders", "extract-json-is-input", "gist", "extract", "{T}/rec.csv", "--json", "{T}/rec.csv", keep=("rec.csv",), must=(r"--json", r"rec\.csv")),
    row("loaders", "check-json-is-input", "gist", "check", "{T}/trial.npz", "--task", "cylinder_rotation", "--json", "{T}/trial.npz", keep=("trial.npz",), must=(r"--json", r"trial\.npz")),
    row("backends", "emulator-link-existing-file", "glove-emulator", "--link", "{T}/plan.yaml", "--duration", "1", keep=("plan.yaml",), must=(r"--link", r"plan\.yaml"), sub=True),
    row("learn", "existing-run-without-resume", *LEARN, "--out", "{T}/run_existing", keep=("run_existing",), must=(r"run_existing", r"--resume")),
    row("learn", "resume-without-checkpoint", *LEARN, "--resume", "--out", "{T}/fresh", must=(r"fresh", r"checkpoint")),
    # -- bad trial .npz files, corrupt checkpoints and refine states -------------------------------
    row("loaders", "check-trial-empty", "gist", "check", "{F}/trial_empty.npz", "--task", "cylinder_rotation", must=r"trial_empty\.npz"),
    row("loaders", "check-trial-truncated", "gist", "check", "{F}/trial_truncated.npz", "--task", "cylinder_rotation", must=r"trial_truncated\.npz"),
    row("loaders", "check-trial-header-not-dict", "gist", "check", "{F}/trial_header_list.npz", "--task", "cylinder_rotation", must=(r"trial_header_list\.npz", r"header")),
    row("loaders", "check-trial-short-arrays", "gist", "check", "{F}/trial_short.npz", "--task", "cylinder_rotation", must=r"trial_short\.npz"),
    row("learn", "resume-corrupt-checkpoint", *LEARN, "--resume", "--out", "{T}/run_corrupt", keep=("run_corrupt",), must=(r"run_corrupt", r"checkpoint")),
    row("learn", "refine-corrupt-state", *REFINE, "--session", "{T}/session_corrupt", keep=("session_corrupt",), must=r"refine_state\.json"),
    # -- a task with an unknown signal: refused when read, not when checking ------------------------
    row("loaders", "check-task-unknown-signal", "gist", "check", "{F}/trial.npz", "--task", "{F}/task_signal.yaml", must=(r"task_signal\.yaml", r"object\.rotashun")),
    # -- unknown URL options ("did you mean"), and bad URL values ----------------------------------
    row("backends", "play-url-option-typo", "play", "{F}/plan.yaml", "--hand", "mujoco://cylinder?frcition=0.6", must=(r"frcition", r"friction")),
    row("backends", "refine-url-option-typo", "refine", "{F}/plan.yaml", "--hand", "mujoco://cylinder?frcition=0.6", "--session", "{T}/s", must=(r"frcition", r"friction")),
    row("backends", "fake-tau-neg", "play", "{F}/plan.yaml", "--hand", "fake://?tau=-1", must=(r"tau", r"-1")),
    row("backends", "fake-tau-nan", "play", "{F}/plan.yaml", "--hand", "fake://?tau=nan", must=(r"tau", r"nan")),
    row("backends", "vcan-server-port-neg", "vcan-server", "--port", "-1", must=(r"--port", r"-1"), sub=True),
    row("backends", "vcan-server-port-70000", "vcan-server", "--port", "70000", must=(r"--port", r"70000"), sub=True),
    row("backends", "virtual-hand-port-70000", "virtual-hand", "--port", "70000", must=(r"--port", r"70000"), sub=True),
    row("backends", "emulator-fault-unknown", "glove-emulator", "--fault", "bogus@1", "--duration", "1", must=(r"--fault", r"bogus"), sub=True),
    # -- duplicate keys, alias bombs, non-finite values in data files ----------------------------
    row("loaders", "sim-plan-duplicate-key", "sim", "cylinder", "--play", "{F}/plan_dup.yaml", must=(r"plan_dup\.yaml", r"frames", r"duplicate|twice|more than once")),
    row("loaders", "sim-plan-billion-laughs", "sim", "cylinder", "--play", "{F}/laughs.yaml", must=r"laughs\.yaml", sub=True),
    row("loaders", "sim-plan-rate-inf", "sim", "cylinder", "--play", "{F}/plan_rate_inf.yaml", must=(r"plan_rate_inf\.yaml", r"rate_hz", r"inf"), sub=True),
    row("loaders", "sim-plan-rate-1e-300", "sim", "cylinder", "--play", "{F}/plan_rate_tiny.yaml", must=(r"plan_rate_tiny\.yaml", r"rate_hz", r"1e-300"), sub=True),
    row("safety", "hand-spec-max-velocity-inf", "play", "{F}/plan.yaml", "--hand", "shadow-can://?channel=handio-table&hand={F}/spec_inf.yaml", must=(r"spec_inf\.yaml", r"max_velocity", r"inf")),
    # -- a layout without fingers, a 1-row recording: refused, not an empty gist with exit 0 -------
    row("loaders", "extract-layout-no-fingers", "gist", "extract", "{F}/rec.csv", "--glove", "{F}/layout_nofingers.yaml", must=(r"layout_nofingers\.yaml", r"fingers")),
    row("loaders", "extract-one-row", "gist", "extract", "{F}/one_row.csv", must=(r"one_row\.csv", r"row|frame")),
    # -- the command door itself (handio.cli) ------------------------------------------------------
    row("cli", "sim-seed-neg", "sim", "cylinder", "--play", "{F}/plan.yaml", "--seed", "-1", must=(r"--seed", r"-1")),
    row("cli", "sim-seed-text", "sim", "cylinder", "--play", "{F}/plan.yaml", "--seed", "abc", must=(r"--seed", r"abc")),
    row("cli", "sim-plot-missing-folder", "sim", "cylinder", "--play", "{F}/plan.yaml", "--plot", "{T}/missing/t.png", must=(r"--plot", r"missing"), sub=True),
    row("cli", "sim-plot-folder", "sim", "cylinder", "--play", "{F}/plan.yaml", "--plot", "{F}/out_folder", must=(r"--plot", r"out_folder")),
    row("cli", "sim-save-unwritable", "sim", "cylinder", "--play", "{F}/plan.yaml", "--save", f"{UNWRITABLE}/t.npz", must=(r"--save", UNWRITABLE), needs_unwritable=True),
    row("cli", "sim-save-is-input", "sim", "cylinder", "--play", "{T}/plan.yaml", "--save", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--save", r"plan\.yaml")),
    row("cli", "sim-plot-is-input", "sim", "cylinder", "--play", "{T}/plan.yaml", "--plot", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--plot", r"plan\.yaml")),
    row("cli", "sim-plot-is-save", "sim", "cylinder", "--play", "{F}/plan.yaml", "--save", "{T}/t.npz", "--plot", "{T}/t.npz", must=(r"--plot", r"t\.npz")),
    row("cli", "sim-scene-unknown", "sim", "moon", "--play", "{F}/plan.yaml", must=(r"moon", r"cylinder")),
    row("cli", "sim-scene-with-url-options", "sim", "cylinder?friction=0", "--play", "{F}/plan.yaml", must=r"cylinder\?friction=0"),
    row("cli", "sim-play-missing", "sim", "cylinder", must=r"--play"),
    row("cli", "play-url-without-scheme", "play", "{F}/plan.yaml", "--hand", "cylinder", must=(r"cylinder", r"scheme")),
    row("cli", "play-url-unknown-backend", "play", "{F}/plan.yaml", "--hand", "mujuco://cylinder", must=(r"mujuco", r"mujoco"), sub=True),
    row("cli", "demo-out-is-file", "demo", "--quick", "--out", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--out", r"plan\.yaml")),
    row("cli", "unknown-command", "frobnicate", must=r"frobnicate"),
    row("cli", "learn-unknown-task", "learn", "no_such_task", "--out", "{T}/run", must=r"no_such_task"),
    row("cli", "learn-unknown-algo", *LEARN, "--algo", "xyz", "--out", "{T}/run", must=(r"--algo", r"xyz")),
    row("cli", "link-fault-exit-3", "play", "{F}/plan.yaml", "--hand", "shadow-can://?channel=handio-table-nobody", must=r"answer", code=3, warnings_ok=True),
    row("cli", "sim-url-seed-twice", "sim", "mujoco://cylinder?seed=1", "--play", "{F}/plan.yaml", "--seed", "2", must=(r"--seed 2", r"seed=1")),
    row("cli", "sim-url-option-typo", "sim", "mujoco://cylinder?frcition=0.6", "--play", "{F}/plan.yaml", must=(r"frcition", r"friction")),
    row("cli", "sim-url-unknown-backend", "sim", "mujuco://cylinder", "--play", "{F}/plan.yaml", must=(r"mujuco", r"mujoco")),
    row("cli", "sim-view-not-mujoco", "sim", "fake://", "--play", "{F}/plan.yaml", "--view", must=(r"--view", r"fake://")),
    row("cli", "play-save-is-input", "play", "{T}/plan.yaml", "--hand", "fake://", "--save", "{T}/plan.yaml", keep=("plan.yaml",), must=(r"--save", r"plan\.yaml")),
    row("cli", "play-save-missing-folder", "play", "{F}/plan.yaml", "--hand", "fake://", "--save", "{T}/missing/t.npz", must=(r"--save", r"missing")),
]

GOOD = [
    row("cli", "good-help", "--help", code=0),
    row("cli", "good-hands", "hands", code=0),
    row("cli", "good-sim-save", "sim", "cylinder", "--play", "{F}/plan.yaml", "--save", "{T}/t.npz", code=0, creates=("t.npz",)),
    row("cli", "good-play-fake-hand", "play", "{F}/plan.yaml", "--hand", "fake://", code=0),
    row("cli", "good-sim-url-save", "sim", "mujoco://cylinder?friction=0.6&object_scale=1.1", "--play", "{F}/plan.yaml", "--save", "{T}/t.npz", code=0, creates=("t.npz",)),
    row("cli", "good-play-save", "play", "{F}/plan.yaml", "--hand", "fake://", "--save", "{T}/t.npz", code=0, creates=("t.npz",)),
    row("cli", "good-sim-plot", "sim", "cylinder", "--play", "{F}/plan.yaml", "--plot", "{T}/t.png", code=0, creates=("t.png",), sub=True),
    row("loaders", "good-extract-csv", "gist", "extract", "{F}/rec.csv", "--json", "{T}/g.json", code=0, creates=("g.json",)),
    row("loaders", "good-extract-bom-csv", "gist", "extract", "{F}/bom.csv", code=0),
    row("loaders", "good-extract-mcap", "gist", "extract", "{F}/rec.mcap", code=0),
    row("loaders", "good-export", "export", "{F}/rec.mcap", "--out", "{T}/o.csv", code=0, creates=("o.csv",)),
    row("loaders", "good-synth", "gist", "synth", "screw_cap", "--out", "{T}/synth", code=0),
    row("learn", "good-learn", *LEARN, "--out", "{T}/run", code=0, creates=("run/best_plan.yaml",), slow=True, sub=True),
]
# fmt: on


def _param(r: Row) -> object:
    marks = [pytest.mark.slow] if r.slow else []
    if r.needs_unwritable:
        marks.append(pytest.mark.skipif(not UNWRITABLE_OK, reason=f"{UNWRITABLE} is writable here"))
    return pytest.param(r, id=r.id, marks=marks)


def _expand(args: tuple[str, ...], files: Path, tmp: Path) -> list[str]:
    return [a.replace("{F}", str(files)).replace("{T}", str(tmp)) for a in args]


def _snapshot(path: Path) -> dict[str, bytes]:
    """The bytes of a file, or of every file under a folder (by relative name)."""
    if path.is_dir():
        return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}
    return {"": path.read_bytes()} if path.is_file() else {}


def run_row(r: Row, files: Path, tmp: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """Run a row's command line; returns (exit code, stderr)."""
    argv = _expand(r.argv, files, tmp)
    if r.sub:
        limit = SLOW_TIMEOUT_S if r.slow else SUB_TIMEOUT_S
        try:
            done = subprocess.run(
                [str(HANDIO), *argv], cwd=tmp, capture_output=True, text=True, timeout=limit, stdin=subprocess.DEVNULL
            )
        except subprocess.TimeoutExpired:
            pytest.fail(f"[{r.area}] still running after {limit} s: the bad value was accepted")
        return done.returncode, done.stderr
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse: --help, and its own errors
        code = exc.code if isinstance(exc.code, int) else 1
    return code, capsys.readouterr().err


@pytest.mark.parametrize("r", [_param(r) for r in BAD])
def test_bad_input_is_one_line_and_exit_2(
    r: Row, bad_files: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in r.keep:
        _copy(bad_files / name, tmp_path / name)
    before = {name: _snapshot(tmp_path / name) for name in r.keep}
    code, err = run_row(r, bad_files, tmp_path, capsys)
    where = f"[{r.area}] {' '.join(r.argv)}"
    assert "Traceback" not in err, f"{where}: a traceback\n{err[-3000:]}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines, f"{where}: exit {code} with nothing on stderr"
    if not r.warnings_ok:
        assert len(lines) == 1, f"{where}: {len(lines)} lines on stderr:\n" + "\n".join(lines[:8])[:3000]
    line = lines[-1]
    assert len(line) < MAX_LINE, f"{where}: a line of {len(line)} characters: {line[:400]}"
    assert code == r.code, f"{where}: exit {code}, expected {r.code}: {line}"
    for pattern in r.must:
        expected = pattern.replace("{F}", str(bad_files)).replace("{T}", str(tmp_path))
        assert re.search(expected, line, re.IGNORECASE), f"{where}: {pattern!r} not in: {line}"
    for name, snapshot in before.items():
        assert _snapshot(tmp_path / name) == snapshot, f"{where}: {name} changed"


@pytest.mark.parametrize("r", [_param(r) for r in GOOD])
def test_good_baseline_exits_0(r: Row, bad_files: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run_row(r, bad_files, tmp_path, capsys)
    where = f"[{r.area}] {' '.join(r.argv)}"
    assert "Traceback" not in err, f"{where}: a traceback\n{err[-3000:]}"
    assert code == 0, f"{where}: exit {code}: {err[-1000:]}"
    for name in r.creates:
        assert (tmp_path / name).is_file(), f"{where}: did not write {name}"


def test_the_table_covers_every_area_with_enough_rows() -> None:
    """Issue 29: at least 60 bad-input rows and at least 6 good baselines, ids unique."""
    ids = [r.id for r in BAD + GOOD]
    assert len(set(ids)) == len(ids)
    assert len(BAD) >= 60 and len(GOOD) >= 6
    assert {r.area for r in BAD} == {"loaders", "learn", "safety", "backends", "cli"}


def _copy(src: Path, dst: Path) -> None:
    if src.is_dir():
        shutil.copytree(src, dst)
    else:
        shutil.copy2(src, dst)


# -- the API door: targets a hand refuses with one line (area: safety) ---------------------------
API_TARGETS = [
    pytest.param("abc", r"abc", id="safety-api-command-string"),
    pytest.param({1: 0.5}, r"\b1\b", id="safety-api-command-int-key"),
    pytest.param(np.full(20, 0.1 + 0.2j), r"complex|0\.1\+0\.2j", id="safety-api-command-complex"),
]


@pytest.mark.parametrize(("targets", "must"), API_TARGETS)
def test_api_command_refuses_bad_targets_with_one_line(targets: object, must: str) -> None:
    """``hand.command("abc")``, ``{1: 0.5}``, complex targets: a HandIOError naming the value."""
    from handio.errors import HandIOError
    from handio.testing import FakeHand

    with FakeHand() as hand:
        if isinstance(targets, np.ndarray):
            targets = np.resize(targets, hand.spec.n_actuators)
        with pytest.raises(HandIOError) as info:
            hand.command(targets)  # type: ignore[arg-type]
    text = str(info.value)
    assert "\n" not in text and len(text) < MAX_LINE, text[:400]
    assert re.search(must, text, re.IGNORECASE), text
