from handio.config import builtin_config_dir, config_path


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
