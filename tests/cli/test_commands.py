"""The door loads only the command that runs; backends and plugins add commands by entry point."""

from __future__ import annotations

import json
import subprocess
import sys
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from gist.synth import SENSORS_22, generate
from handio.cli import commands, main
from handio.recording.glove_files import GloveRecording, save_glove_recording_csv

HEAVY = ("can", "cantools")
"""python-can and cantools: what ``handio gist extract`` used to load for the CAN commands' parsers."""

PROBE = """
import json, sys
from importlib.metadata import entry_points
main = next(iter(entry_points(group="console_scripts", name="handio"))).load()
try:
    code = main(sys.argv[1:])
except SystemExit as exc:  # --help
    code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""
"""Run the installed console script's entry point in this interpreter, then list what it loaded."""


def loaded(args: list[str], cwd: Path) -> tuple[int, set[str]]:
    """(exit code, modules loaded) of ``handio ARGS`` in a fresh interpreter (-I: not the checkout)."""
    done = subprocess.run(
        [sys.executable, "-I", "-c", PROBE, *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    return report["code"], set(report["modules"])


def tops(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


@pytest.mark.slow
def test_gist_extract_loads_no_python_can_or_cantools(tmp_path):
    demo = generate("screw_cap")[0]
    rec = tmp_path / "rec.csv"
    save_glove_recording_csv(rec, GloveRecording(demo.times, demo.raw, SENSORS_22, "screw_cap"))
    code, modules = loaded(["gist", "extract", str(rec), "--json", "g.json"], tmp_path)
    assert code == 0 and (tmp_path / "g.json").exists()
    assert "gist.action" in modules  # the probe sees what the command imported
    assert not tops(modules) & set(HEAVY), sorted(m for m in modules if m.split(".")[0] in HEAVY)[:5]
    assert not any(m.startswith("backends.shadow_can") for m in modules)


@pytest.mark.slow
def test_a_can_command_does_load_python_can(tmp_path):
    """The control: the same probe sees python-can where a command needs it."""
    code, modules = loaded(["vcan-server", "--help"], tmp_path)
    assert code == 0 and "can" in modules


def _plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, entries: dict[str, str], source: str) -> None:
    """A third-party package ``handio_plugin_probe`` with ``entries`` in ``handio.commands``."""
    (tmp_path / "handio_plugin_probe.py").write_text(source, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    eps = [EntryPoint(name, value, commands.ENTRY_POINT_GROUP) for name, value in entries.items()]
    monkeypatch.setattr(commands, "entry_points", lambda group: eps if group == commands.ENTRY_POINT_GROUP else [])


PLUGIN = """
import argparse


def add(subparsers):
    p = subparsers.add_parser("bench", help="a third-party bench")
    p.add_argument("--n", type=int, default=1)
    p.set_defaults(func=lambda args: print(f"bench ran {args.n}") or 0)


def add_sim(subparsers):
    subparsers.add_parser("sim", help="a plugin that wants to replace sim")


def add_nothing(subparsers):
    pass
"""


def test_a_plugin_adds_a_command_listed_in_help_and_run(tmp_path, monkeypatch, capsys):
    _plugin(tmp_path, monkeypatch, {"bench": "handio_plugin_probe:add"}, PLUGIN)
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    assert "a third-party bench" in capsys.readouterr().out
    assert main(["bench", "--n", "3"]) == 0
    assert capsys.readouterr().out == "bench ran 3\n"


def test_a_broken_plugin_is_listed_and_refused_in_one_line(tmp_path, monkeypatch, capsys):
    entries = {"gone": "handio_plugin_missing:add", "empty": "handio_plugin_probe:add_nothing"}
    _plugin(tmp_path, monkeypatch, entries, PLUGIN)
    with pytest.raises(SystemExit):
        main(["--help"])
    listing = capsys.readouterr().out
    assert "gone" in listing and "unavailable" in listing
    assert main(["gone", "--anything"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "handio_plugin_missing" in err
    assert main(["empty"]) == 2
    assert "did not add the command 'empty'" in capsys.readouterr().err
    assert main(["hands"]) == 0  # the other commands are unaffected


def test_a_plugin_cannot_replace_a_handio_command(tmp_path, monkeypatch):
    _plugin(tmp_path, monkeypatch, {"sim": "handio_plugin_probe:add_sim"}, PLUGIN)
    assert commands.available_commands()["sim"] == commands.BUILTIN["sim"]


def test_the_built_in_backends_register_their_commands_by_entry_point():
    found = commands.available_commands()
    assert found["virtual-hand"] == found["vcan-server"] == "backends.shadow_can.cli:add_parsers"
    assert found["glove-emulator"] == "handio.cli.glove_emulator:add_parsers"  # replays the wings' sources
    assert not set(found) - set(commands.BUILTIN) - {"virtual-hand", "vcan-server"}
