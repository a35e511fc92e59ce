"""A name map is data: its ``model`` names a file and never runs code or leaves the allowed
folders (issue 29, item 4)."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from backends.mujoco import MujocoHand, load_name_map
from backends.mujoco.model_files import resolve_model_file
from handio.config import CONFIG_DIR_ENV, short_repr
from handio.errors import BackendNotAvailableError, ConfigError, HandInitializationError

HANDIO_DIR = Path(importlib.util.find_spec("handio").origin).parent
REPO = HANDIO_DIR.parent
ZEN = "Beautiful is better than ugly"


def _map(folder: Path, model: str, name: str = "map.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(f"model: {model!r}\njoints: {{}}\nactuators: {{}}\n")
    return path


def _run(code: str, extra_path: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a fresh interpreter: an import there cannot hide behind one made here."""
    env = dict(os.environ)
    if extra_path is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(extra_path), env.get("PYTHONPATH", "")])
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, cwd=REPO, env=env, timeout=120
    )


@pytest.mark.slow
def test_a_model_naming_a_module_does_not_import_it(tmp_path):
    path = _map(tmp_path, "this:x.xml")
    done = _run(f"""
        import sys
        from backends.mujoco import MujocoHand
        from handio.errors import ConfigError
        try:
            MujocoHand(name_map={str(path)!r})
        except ConfigError as exc:
            print("ConfigError:", exc)
        print("imported:", "this" in sys.modules)
    """)
    assert ZEN not in done.stdout + done.stderr, "the map ran 'import this'"
    assert "imported: False" in done.stdout
    error = next(line for line in done.stdout.splitlines() if line.startswith("ConfigError:"))
    assert "'this' is a module, not a package" in error


@pytest.mark.slow
def test_a_package_named_by_a_map_is_found_but_not_executed(tmp_path):
    marker = tmp_path / "executed"
    package = tmp_path / "site" / "sidefx_pkg"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    (package / "hand.xml").write_text("<mujoco/>\n")
    path = _map(tmp_path / "maps", "sidefx_pkg:hand.xml")
    done = _run(
        f"""
        import sys
        from backends.mujoco import MujocoHand, load_name_map
        print("model:", load_name_map({str(path)!r}).model)
        try:
            MujocoHand(name_map={str(path)!r})
        except Exception as exc:
            print(type(exc).__name__, exc)
        print("imported:", "sidefx_pkg" in sys.modules)
        """,
        extra_path=tmp_path / "site",
    )
    assert not marker.exists(), "the package's __init__ ran"
    assert f"model: {(package / 'hand.xml').resolve()}" in done.stdout, done.stdout + done.stderr
    assert "imported: False" in done.stdout


@pytest.mark.parametrize("escape", ["../../../etc/passwd", "../" * 30 + "etc/passwd", "/etc/passwd"])
def test_a_package_path_that_leaves_the_package_is_refused(tmp_path, escape):
    path = _map(tmp_path, f"handio:{escape}")
    with pytest.raises(ConfigError) as info:
        MujocoHand(name_map=path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 300
    # the value is quoted cut to 60 characters, so that the line stays short whatever the path
    assert message.startswith(f"{path}: model {short_repr('handio:' + escape)}")
    assert "leaves the folder of package 'handio'" in message


def test_an_existing_file_outside_the_package_is_still_refused(tmp_path):
    outside = tmp_path / "outside.xml"
    outside.write_text("<mujoco/>\n")
    relative = os.path.relpath(outside, HANDIO_DIR)
    with pytest.raises(ConfigError, match="leaves the folder of package 'handio'"):
        MujocoHand(name_map=_map(tmp_path / "maps", f"handio:{relative}"))


def test_a_symlink_out_of_the_package_is_refused(tmp_path, monkeypatch):
    outside = tmp_path / "outside.xml"
    outside.write_text("<mujoco/>\n")
    package = tmp_path / "site" / "linky_pkg"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "hand.xml").symlink_to(outside)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    importlib.invalidate_caches()
    with pytest.raises(ConfigError, match="leaves the folder of package 'linky_pkg'"):
        resolve_model_file("linky_pkg:hand.xml")


@pytest.mark.parametrize(
    ("model", "error", "words"),
    [
        ("os.path:x.xml", ConfigError, "not a top-level package name"),
        ("my-pkg:x.xml", ConfigError, "not a top-level package name"),
        ("no_such_package_xyz:x.xml", BackendNotAvailableError, "is not installed"),
        ("handio:configs/no_such_model.xml", ConfigError, "does not exist"),
    ],
)
def test_bad_package_forms_are_one_line(tmp_path, model, error, words):
    with pytest.raises(error, match=words) as info:
        load_name_map(_map(tmp_path, model))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("model", ["../outside.xml", "sub/../../outside.xml"])
def test_a_relative_path_in_a_map_stays_in_its_folder(tmp_path, model):
    (tmp_path / "outside.xml").write_text("<mujoco/>\n")
    with pytest.raises(ConfigError, match="outside the name map's folder"):
        load_name_map(_map(tmp_path / "maps", model))


def test_an_absolute_path_in_a_map_is_refused_outside_the_allowed_folders(tmp_path):
    (tmp_path / "outside.xml").write_text("<mujoco/>\n")
    with pytest.raises(ConfigError, match="outside the name map's folder"):
        load_name_map(_map(tmp_path / "maps", str(tmp_path / "outside.xml")))


def test_paths_next_to_the_map_and_in_the_config_folders_work(tmp_path, monkeypatch):
    maps = tmp_path / "maps"
    (maps / "models").mkdir(parents=True)
    (maps / "models" / "hand.xml").write_text("<mujoco/>\n")
    assert load_name_map(_map(maps, "models/hand.xml")).model == str((maps / "models" / "hand.xml").resolve())
    user = tmp_path / "user_configs"
    (user / "models").mkdir(parents=True)
    (user / "models" / "mine.xml").write_text("<mujoco/>\n")
    monkeypatch.setenv(CONFIG_DIR_ENV, str(user))
    mine = load_name_map(_map(maps, str(user / "models" / "mine.xml"), "user.yaml"))
    assert mine.model == str((user / "models" / "mine.xml").resolve())


def test_a_path_given_by_the_program_is_taken_as_it_is(tmp_path):
    # No data file: the caller (a user's script, a command line) chose this path itself.
    model = tmp_path / "anywhere.xml"
    model.write_text("<mujoco/>\n")
    assert resolve_model_file(str(model)) == model.resolve()


@pytest.mark.slow
def test_the_shipped_gymnasium_map_resolves_without_importing_gymnasium_robotics():
    pytest.importorskip("mujoco")
    if importlib.util.find_spec("gymnasium_robotics") is None:
        pytest.skip("gymnasium-robotics is not installed")
    done = _run("""
        import sys
        from backends.mujoco import load_name_map
        print("model:", load_name_map("gymnasium_robotics_shadow").model)
        print("imported:", "gymnasium_robotics" in sys.modules)
    """)
    assert "manipulate_block.xml" in done.stdout and "imported: False" in done.stdout, done.stderr


def test_a_map_naming_a_broken_model_fails_in_mujoco_not_earlier(tmp_path):
    # The resolution lets a valid path through to MuJoCo, whose error stays a one-line
    # HandInitializationError naming the file.
    (tmp_path / "broken.xml").write_text("not xml\n")
    with pytest.raises(HandInitializationError, match="broken.xml"):
        MujocoHand(name_map=_map(tmp_path, "broken.xml"))
