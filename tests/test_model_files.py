"""Model files checked when they are loaded, and their sample time and units kept (issue 27,
findings 5 and 8): every field of a model file is checked for its type, its range, its shape and
finite values, and an error names the file, the field and the point."""
import json

import numpy as np
import pytest

from ehlib.core import ident
from ehlib.files import model_files

PERIOD = 12


def periodic(dt=None, units=None):
    model = ident.random_periodic_arx(period=PERIOD, na=2, nb=1, delay=1, seed=0)
    if dt is not None:
        model.dt = dt
    if units is not None:
        model.units = units
    return model


def written(tmp_path, edit, name="m.json"):
    data = model_files.model_to_dict(periodic(dt=1e-3, units=("V", "m")))
    edit(data)
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def _set(field, value):
    def edit(data):
        data[field] = value
    return edit


def _set_coefficient(field, point, index, value):
    def edit(data):
        data[field][point][index] = value
    return edit


@pytest.mark.parametrize("edit, message", [
    (_set("delay", -1), r"m\.json: delay: must be an integer >= 0, got -1"),
    (_set("delay", 2.5), r"m\.json: delay: must be an integer >= 0, got 2\.5"),
    (_set("delay", "1"), r"m\.json: delay: must be an integer >= 0, got '1'"),
    (_set("na", True), r"m\.json: na: must be an integer >= 0, got True"),
    (_set_coefficient("B", 3, 0, "abc"), r"m\.json: B, point 3, coefficient 0: expected a number, "
                                         r"got 'abc'"),
    (_set_coefficient("A", 5, 2, "nan"), r"m\.json: A, point 5, coefficient 2: not finite \(nan\)"),
    (_set_coefficient("B", 7, 1, None), r"m\.json: B, point 7, coefficient 1: expected a number"),
    (_set_coefficient("A", 2, 0, 0.5), r"m\.json: A, point 2, coefficient 0: must be 1"),
    (_set("A", [[1.0, 0.1]] * PERIOD), r"m\.json: A, point 0: expected 3 coefficients, got 2"),
    (_set("dt", -1e-3), r"m\.json: dt: must be a positive sample time in s, got -0\.001"),
    (_set("dt", "fast"), r"m\.json: dt: must be a positive sample time in s, got 'fast'"),
    (_set("units", ["V"]), r"m\.json: units: expected \[input unit, output unit\]"),
    (_set("units", ["V", 3]), r"m\.json: units: expected \[input unit, output unit\]"),
    (_set("version", 1.5), r"m\.json: version: must be an integer"),
    (_set("kind", "arma"), r"m\.json: kind: expected 'lti' or 'periodic', got 'arma'"),
    (_set("window", -2), r"m\.json: window: must be an integer >= 0, got -2"),
])
def test_a_model_file_with_a_bad_field_is_refused_naming_file_field_and_point(tmp_path, edit,
                                                                             message):
    """Finding 5: ``delay: -1`` loaded and was checked stable, 2.5 was read as 2, strings passed
    as coefficients and NaN failed later naming neither the file nor the point."""
    path = written(tmp_path, edit)
    with pytest.raises(ValueError, match=message):
        model_files.load_model(path)


def test_a_missing_field_is_named(tmp_path):
    path = written(tmp_path, lambda data: data.pop("B"))
    with pytest.raises(ValueError, match=r"m\.json: B: missing"):
        model_files.load_model(path)


def test_sample_time_and_units_are_stored_and_used_by_to_control(tmp_path):
    """Finding 8: a model file held no sample time or units; to_control needed dt by hand."""
    model = periodic(dt=0.5e-3, units=("V", "m"))
    again = model_files.load_model(model_files.save_model(model, tmp_path / "m.json"))
    assert again.dt == 0.5e-3 and again.units == ("V", "m")
    lifted = again.to_control()                      # no dt by hand: the stored one
    assert lifted.dt == PERIOD * 0.5e-3
    lti = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1, dt=1e-3,
                         units=("V", "m"))
    back = model_files.load_model(model_files.save_model(lti, tmp_path / "lti.json"))
    assert back.to_control().dt == 1e-3 and back.units == ("V", "m")
    with pytest.raises(ValueError, match="dt: the model has no sample time"):
        periodic().to_control()


def test_a_version_1_file_without_sample_time_still_loads(tmp_path):
    data = model_files.model_to_dict(periodic())
    data["version"] = 1
    for key in ("dt", "units"):
        data.pop(key, None)
    (tmp_path / "old.json").write_text(json.dumps(data))
    model = model_files.load_model(tmp_path / "old.json")
    assert model.dt is None and model.units is None
