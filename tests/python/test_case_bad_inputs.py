"""The catalogue of bad case files: each must be refused with a message naming the key and the problem.

Every file in ``bad_cases/`` starts with ``# expect: <text>`` (a substring of the
error message) and ``# key: <dotted key>``; the rest of the file is a complete case
that is valid except for that one problem.
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from grainflow.case import CaseError, load_case  # noqa: E402

BAD = sorted((Path(__file__).parent / "bad_cases").glob("*.toml"))


def _header(path: Path) -> tuple[str, str]:
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# expect: "), f"{path.name}: first line must be '# expect: ...'"
    assert lines[1].startswith("# key: "), f"{path.name}: second line must be '# key: ...'"
    return lines[0][len("# expect: "):], lines[1][len("# key: "):]


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_check_and_run_refuse_alike(path, tmp_path, capsys):
    """`grainflow check` passing means `grainflow run` runs: both refuse every catalogue case, with the same
    exit status and the same message (the engine's own refusals included: check builds the engine's side)."""
    from grainflow.cli import main

    rc_check = main(["check", str(path)])
    err_check = capsys.readouterr().err
    rc_run = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"])
    err_run = capsys.readouterr().err
    assert rc_check == rc_run == 2, (rc_check, rc_run, err_check, err_run)
    assert err_check == err_run
    assert not (tmp_path / "out").exists()  # a refused run writes nothing


def test_catalogue_is_large_enough():
    assert len(BAD) >= 30


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_case_is_refused(path):
    expect, key = _header(path)
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert expect in msg, msg
    assert key in msg, msg
    assert str(path) in msg  # the file is named
    # the expected text belongs to the problem reported for that key
    mine = [p.message for p in info.value.problems if p.key == key]
    assert mine, (key, info.value.keys)
    assert any(expect in m for m in mine), mine


def test_value_message_has_value_range_unit_and_description():
    path = Path(__file__).parent / "bad_cases" / "youngs_modulus_below_liggghts_bound.toml"
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    for part in ("materials[0].youngs_modulus", "= 2149.4", ">= 5e6", "[Pa]", "Young's modulus E"):
        assert part in msg, (part, msg)


def test_unknown_key_lists_valid_keys_of_its_table():
    path = Path(__file__).parent / "bad_cases" / "unknown_key_did_you_mean.toml"
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert "valid: name, density, youngs_modulus, poisson_ratio" in msg


def test_unknown_model_lists_valid_names():
    path = Path(__file__).parent / "bad_cases" / "unknown_drag_law.toml"
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert "schiller_naumann, di_felice, gidaspow" in msg and "beetstra" in msg


def test_several_errors_are_reported_together(tmp_path):
    base = (Path(__file__).parent / "bad_cases" / "density_zero.toml").read_text()
    text = (base.replace("poisson_ratio = 0.3", "poisson_ratio = 0.7", 1)
                .replace("restitution = 0.98", "restitution = 0.0")
                .replace("dt = 1e-6", "dtt = 1e-6"))
    p = tmp_path / "many.toml"
    p.write_text(text)
    with pytest.raises(CaseError) as info:
        load_case(p)
    keys = info.value.keys
    for key in ("materials[0].density", "materials[0].poisson_ratio", "material_pairs[0].restitution",
                "dem.dtt", "dem.dt"):
        assert key in keys, keys
    assert str(info.value).startswith(f"{p}: {len(keys)} errors in case file")


def test_toml_syntax_error_and_missing_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[simulation\nend_time = 1\n")
    with pytest.raises(CaseError, match="TOML syntax error"):
        load_case(p)
    with pytest.raises(CaseError, match="cannot read case file"):
        load_case(tmp_path / "absent.toml")


def test_case_error_is_a_value_error():
    assert issubclass(CaseError, ValueError)


def test_module_entry_point_reports_and_fails(capsys):
    from grainflow.case.__main__ import main

    assert main([str(Path(__file__).parent / "bad_cases" / "dt_zero.toml")]) == 1
    assert "dem.dt = 0.0: out of range" in capsys.readouterr().err
