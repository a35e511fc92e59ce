from pathlib import Path

import pytest
from pydantic import BaseModel, ConfigDict

from handio.config import MESSAGE_LIMIT, builtin_config_dir, config_path, load_json, load_model, load_yaml
from handio.errors import ConfigError


def test_configs_ship_with_the_package_and_are_found_from_anywhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert (builtin_config_dir() / "hands" / "shadow_e_right.yaml").is_file()
    assert config_path("hands", "shadow_e_right.yaml").is_file()


def test_user_config_dir_overrides_one_file(tmp_path, monkeypatch):
    (tmp_path / "hands").mkdir()
    own = tmp_path / "hands" / "shadow_e_right.yaml"
    own.write_text("name: mine\n")
    monkeypatch.setenv("HANDIO_CONFIG_DIR", str(tmp_path))
    assert config_path("hands", "shadow_e_right.yaml") == own
    # Files the user did not override still come from the package.
    assert config_path("hands", "shadow_e_left.yaml").parent == builtin_config_dir() / "hands"


# -- the one door: YAML and JSON refused at the first bad byte, on one short line --------------


@pytest.mark.parametrize(
    "text, line",
    [
        ("name: a\nraw_bits: 8\nraw_bits: 12\n", 3),  # PyYAML kept the last silently
        ("fingers:\n  TH: {v2: x}\n  TH: {v2: y}\n", 3),
        ("a: {b: 1, b: 2}\n", 1),
    ],
)
def test_a_key_given_twice_is_refused_with_its_line(tmp_path, text, line):
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=rf"line {line}, .*given twice"):
        load_yaml(path)


def test_aliases_are_refused_and_a_billion_laughs_costs_one_short_line(tmp_path):
    lol = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for p, q in zip("bcdefghi", "abcdefgh"):
        lol += f"{p}: &{p} [" + ",".join([f"*{q}"] * 9) + "]\n"
    path = tmp_path / "laughs.yaml"
    path.write_text(lol + "name: *i\n")
    with pytest.raises(ConfigError, match=r"alias \*a is not accepted") as err:
        load_yaml(path)
    assert len(str(err.value)) < MESSAGE_LIMIT and "\n" not in str(err.value)
    (tmp_path / "merge.yaml").write_text("base: &b {x: 1}\nother:\n  <<: *b\n")
    with pytest.raises(ConfigError, match="alias"):
        load_yaml(tmp_path / "merge.yaml")


class _Small(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    count: int


def test_validation_errors_are_one_capped_line(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text("name: x\ncount: [" + ",".join(["1"] * 5_000) + "]\n" + "".join(f"k{i}: 1\n" for i in range(500)))
    with pytest.raises(ConfigError, match=r"big.yaml: count: ") as err:
        load_model(_Small, path)
    assert len(str(err.value)) <= MESSAGE_LIMIT and "\n" not in str(err.value)


@pytest.mark.parametrize(
    "content, match",
    [
        (b"\xff\xfename: x\n", "not UTF-8"),
        (b"[" * 1_500 + b"]" * 1_500, "nested too deeply"),  # nested too deeply, not a RecursionError
        (b"", "empty"),
        (b"- a\n---\n- b\n", "single document"),
    ],
)
@pytest.mark.slow
def test_bad_yaml_bytes_are_one_line(tmp_path, content, match):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=match) as err:
        load_model(_Small, path)
    assert len(str(err.value)) <= MESSAGE_LIMIT


def test_a_folder_and_a_byte_order_mark(tmp_path):
    (tmp_path / "d.yaml").mkdir()
    with pytest.raises(ConfigError, match="is a folder"):
        load_yaml(tmp_path / "d.yaml")
    (tmp_path / "bom.yaml").write_bytes(b"\xef\xbb\xbfname: x\ncount: 2\n")
    assert load_model(_Small, tmp_path / "bom.yaml").count == 2


@pytest.mark.parametrize(
    "text, match",
    [
        ('{"a": 1, "a": 2}', "given twice"),
        ('{"a": NaN}', "NaN is not a JSON number"),
        ("[" * 100_000, "not valid JSON"),
        ('{"a": ', "line 1, column 7"),
    ],
)
def test_bad_json_is_one_line(tmp_path, text, match):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_json(path)
    path.write_text('{"a": 1, "b": [1.5, null]}')
    assert load_json(path) == {"a": 1, "b": [1.5, None]}


# -- the one name-or-path resolver -----------------------------------------------------------------


def test_a_name_resolves_with_or_without_its_suffix_and_a_path_as_it_is(tmp_path, monkeypatch):
    from handio.config import builtin_config_dir, resolve_config

    monkeypatch.delenv("HANDIO_CONFIG_DIR", raising=False)
    monkeypatch.chdir(tmp_path)  # no file of that name here
    built_in = builtin_config_dir() / "gloves" / "cyberglove_22.yaml"
    assert resolve_config("cyberglove_22", "gloves") == built_in
    assert resolve_config("cyberglove_22.yaml", "gloves") == built_in
    own = tmp_path / "mine.yaml"
    own.write_text("x: 1\n")
    assert resolve_config(own, "gloves") == own  # absolute path
    assert resolve_config("mine.yaml", "gloves") == Path("mine.yaml")  # an existing relative file
    with pytest.raises(ConfigError, match=r"'sub/none\.yaml' does not exist"):
        resolve_config("sub/none.yaml", "gloves")  # a path is never looked up by name


def test_the_user_config_dir_comes_first_and_an_unknown_name_lists_the_known_ones(tmp_path, monkeypatch):
    from handio.config import resolve_config

    (tmp_path / "tasks").mkdir()
    (tmp_path / "tasks" / "cylinder_rotation.yaml").write_text("stages: []\n")
    monkeypatch.setenv("HANDIO_CONFIG_DIR", str(tmp_path))
    assert resolve_config("cylinder_rotation", "tasks") == tmp_path / "tasks" / "cylinder_rotation.yaml"
    with pytest.raises(ConfigError, match=r"did you mean 'cylinder_rotation'\?.*known: .*screw_cap"):
        resolve_config("cylinder_rotaton", "tasks")


@pytest.mark.parametrize(
    "load, name",
    [
        ("handio.spec:load_hand_spec", "shadow_e_right"),
        ("handio.controller:load_trial_plan", "cylinder_rotation_learned"),
        ("handio.recording.trials:load_task", "cylinder_rotation"),
    ],
)
def test_every_loader_takes_a_name_with_or_without_suffix(load, name):
    import importlib

    module, _, function = load.partition(":")
    loader = getattr(importlib.import_module(module), function)
    assert loader(name) == loader(f"{name}.yaml")
