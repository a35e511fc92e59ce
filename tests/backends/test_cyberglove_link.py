"""``glove-emulator --link PATH`` replaces only symlinks and removes only its own (issue 29,
item 6): a file the user had at that path, or put there meanwhile, survives."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from backends.cyberglove import CyberGlove, GloveEmulator
from handio.errors import ConfigError
from handio.testing import eventually

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


def test_an_existing_file_at_the_link_path_is_refused_and_kept(tmp_path):
    precious = tmp_path / "notes.txt"
    precious.write_text("my data\n")
    with pytest.raises(ConfigError, match="exists and is a file, not a symlink"):
        GloveEmulator(link=precious)
    assert precious.read_text() == "my data\n"


def test_an_existing_folder_at_the_link_path_is_refused_and_kept(tmp_path):
    folder = tmp_path / "glove"
    folder.mkdir()
    (folder / "inside").write_text("x")
    with pytest.raises(ConfigError, match="is a folder"):
        GloveEmulator(link=folder)
    assert (folder / "inside").read_text() == "x"


@pytest.mark.slow
def test_the_cli_refuses_an_existing_file_in_one_line(tmp_path):
    precious = tmp_path / "notes.txt"
    precious.write_text("my data\n")
    done = subprocess.run(
        [HANDIO, "glove-emulator", "--link", str(precious), "--duration", "0.5"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert precious.read_text() == "my data\n"
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"handio: error: --link {str(precious)!r} exists and is a file, not a symlink; "
        "the emulator replaces only its own links"
    ]


def test_a_file_beside_the_link_is_not_taken_for_a_temporary(tmp_path):
    beside = tmp_path / "glove.tmp"  # the name the old code used for its temporary link
    beside.write_text("mine\n")
    with GloveEmulator(link=tmp_path / "glove") as emu:
        assert os.path.realpath(emu.port).startswith("/dev/")
    assert beside.read_text() == "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["glove.tmp"]  # our link gone, no litter


def test_a_stale_symlink_is_replaced_and_ours_removed_at_the_end(tmp_path):
    link = tmp_path / "glove"
    link.symlink_to("/dev/pts/no-such-pty")  # left by a run that was killed
    with GloveEmulator(link=link) as emu, CyberGlove(emu.port, rate=100) as glove:
        glove.read(1.0)
    assert not os.path.lexists(link)


def test_a_link_someone_else_replaced_is_left_alone(tmp_path):
    link = tmp_path / "glove"
    target = tmp_path / "elsewhere"
    target.write_text("theirs\n")
    with GloveEmulator(link=link):
        link.unlink()
        link.symlink_to(target)  # a user (or a second emulator) points the path elsewhere
    assert link.is_symlink() and link.read_text() == "theirs\n"


def test_a_file_put_at_the_link_while_unplugged_is_not_overwritten(tmp_path, caplog):
    link = tmp_path / "glove"
    with caplog.at_level("WARNING", logger="backends.cyberglove.emulator"), GloveEmulator(link=link) as emu:
        emu.vanish(replug_after=0.1)
        assert not os.path.lexists(link)  # our own link goes with the pty
        link.write_text("written while the glove was away\n")
        assert eventually(lambda: any("no replug" in r.getMessage() for r in caplog.records))
    assert link.read_text() == "written while the glove was away\n"
