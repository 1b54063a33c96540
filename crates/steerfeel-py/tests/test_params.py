"""Parameters from Python: the embedded set, files and TOML text, get/set by dotted path with the
library's validation and eps -> hwa/rwa inheritance, the schema, pickling."""

import pickle

import pytest

import steerfeel as sf


def test_the_embedded_set_is_the_shipped_file_and_the_schema_defaults():
    p = sf.Parameters()
    assert p == sf.Parameters.embedded()
    assert p == sf.Parameters(sf_repo_params("paper.toml"))
    schema = sf.schema()
    assert list(schema) == sf.Parameters.paths()
    # Every key of the embedded set is its schema default (the file is generated from the schema).
    for path, entry in schema.items():
        assert p[path] == entry["default"], path
        assert entry["unit"] and entry["symbol"] and entry["meaning"], path
    assert schema["eps.motor.inertia"]["symbol"] == "J_em"
    assert schema["eps.motor.inertia"]["unit"] == "kg m^2"
    assert schema["eps.worm_drive.lead_angle_deg"]["unit"] == "deg"
    # 29 EPS keys, 24 HWA (no rack), 26 RWA (no steering wheel, no torsion bar), 2 excitation:
    # each system's count includes the 6 keys of its optional LuGre table ([*.lugre]).
    assert len(p) == 81


def sf_repo_params(name):
    from conftest import REPO

    return REPO / "params" / name


def test_setting_an_eps_key_moves_what_inherits_it_and_not_what_is_overridden():
    p = sf.Parameters()
    p["hwa.motor.inertia"] = 1e-3
    p.set("eps.motor.inertia", 2e-3)
    assert p["rwa.motor.inertia"] == 2e-3  # inherits
    assert p["hwa.motor.inertia"] == 1e-3  # overridden
    assert p.is_overridden("hwa.motor.inertia") and not p.is_overridden("rwa.motor.inertia")
    assert p != sf.Parameters()


def test_bad_paths_and_values_raise_the_librarys_message_and_change_nothing():
    p = sf.Parameters()
    with pytest.raises(sf.SteerfeelError, match=r"did you mean `eps\.rack\.damping`"):
        p.get("eps.rack.dampin")
    for bad in (-1.0, 0.0, float("nan"), float("inf")):
        with pytest.raises(sf.SteerfeelError, match=r"> 0"):
            p["eps.motor.inertia"] = bad
    assert p == sf.Parameters()
    with pytest.raises(ValueError, match="strictly between 0 and 90"):
        p["eps.worm_drive.lead_angle_deg"] = 90.0
    assert isinstance(sf.SteerfeelError("x"), ValueError)
    with pytest.raises(FileNotFoundError, match="No such file or directory") as missing:
        sf.Parameters("/nonexistent/steerfeel.toml")
    assert missing.value.filename == "/nonexistent/steerfeel.toml"
    with pytest.raises(sf.SteerfeelError, match="not valid TOML"):
        sf.Parameters.from_toml("[eps\n", name="broken.toml")
    head, rack = sf.Parameters().to_toml().split("[eps.rack]")
    misspelt = head + "[eps.rack]" + rack.replace("damping ", "dampin  ", 1)
    with pytest.raises(sf.SteerfeelError, match=r"unknown key `eps\.rack\.dampin`, did you mean"):
        sf.Parameters.from_toml(misspelt)


def test_toml_text_files_and_pickles_give_back_an_equal_set(tmp_path):
    p = sf.Parameters()
    p["eps.rack.damping"] = 1234.5
    p["hwa.steering_wheel.inertia"] = 0.05
    text = p.to_toml()
    assert "# Moment of inertia of the steering wheel [kg m^2] (J_sw)" in text
    assert sf.Parameters.from_toml(text) == p
    f = tmp_path / "set.toml"
    f.write_text(text)
    q = sf.Parameters.from_file(f)
    assert q == p and q.is_overridden("hwa.steering_wheel.inertia")
    assert sf.Parameters(str(f)) == p
    assert pickle.loads(pickle.dumps(p)) == p
    c = p.copy()
    c["eps.rack.damping"] = 1.0
    assert p["eps.rack.damping"] == 1234.5
    assert p.to_dict()["eps.rack.damping"] == 1234.5


def test_a_set_is_a_mapping_of_its_dotted_keys():
    p = sf.Parameters()
    keys = p.keys()
    # The keys are the TOML file's dotted paths, in file order.
    assert keys == sf.Parameters.paths() and keys[0].startswith("eps.") and "steering_wheel.inertia" not in keys
    assert list(p) == keys and len(p) == len(keys)
    assert p.values() == [p[k] for k in keys]
    assert p.items() == list(zip(keys, p.values()))
    d = dict(p)
    assert d == p.to_dict() and list(d) == keys
    assert "eps.rack.damping" in p and "eps.rack.dampin" not in p and 3 not in p
    assert {**p}["hwa.motor.inertia"] == p["hwa.motor.inertia"]


def test_an_unknown_key_is_a_key_error_naming_it_and_the_closest():
    p = sf.Parameters()
    for key in ("steering_wheel.inertia", "eps.rack.dampin"):
        with pytest.raises(KeyError) as e:
            p[key]
        assert f"`{key}`" in str(e.value) and "did you mean" in str(e.value)
    with pytest.raises(KeyError, match=r"did you mean `eps\.rack\.damping`"):
        p["eps.rack.dampin"] = 1.0
    assert p == sf.Parameters(), "nothing set"


def test_item_assignment_is_the_checked_setter_and_keeps_the_overrides():
    p = sf.Parameters()
    p["hwa.motor.inertia"] = 1e-3
    assert p.is_overridden("hwa.motor.inertia")
    p["eps.motor.inertia"] = 2e-3
    assert p["hwa.motor.inertia"] == 1e-3 and p["rwa.motor.inertia"] == 2e-3
    # The override survives the TOML text (and so a pickle).
    q = sf.Parameters.from_toml(p.to_toml())
    assert q.is_overridden("hwa.motor.inertia") and not q.is_overridden("rwa.motor.inertia")
    with pytest.raises(sf.SteerfeelError, match="> 0"):
        p["eps.motor.inertia"] = -1.0
    assert p["eps.motor.inertia"] == 2e-3
