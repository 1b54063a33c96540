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
        p["eps.rack.dampin"]
    for bad in (-1.0, 0.0, float("nan"), float("inf")):
        with pytest.raises(sf.SteerfeelError, match=r"> 0"):
            p["eps.motor.inertia"] = bad
    assert p == sf.Parameters()
    with pytest.raises(ValueError, match="strictly between 0 and 90"):
        p["eps.worm_drive.lead_angle_deg"] = 90.0
    assert isinstance(sf.SteerfeelError("x"), ValueError)
    with pytest.raises(sf.SteerfeelError, match="cannot read"):
        sf.Parameters("/nonexistent/steerfeel.toml")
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
