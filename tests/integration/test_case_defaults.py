"""A case's own operating points are the defaults of ``dynamics``, ``sweep`` and ``study`` (its ``[dynamics]``
table, else its ``[ltca]`` error set and torques), and the command says what it chose."""
from __future__ import annotations

import pytest

from helixdyn.case import load_case, parse_case
from helixdyn.cli import main
from helixdyn.errors import InputError
from helixdyn.run_defaults import choose_errors, choose_speeds, choose_torques


def test_a_case_without_a_dynamics_table_uses_its_ltca_errors_and_torques():
    case = load_case("example")  # [ltca] errors = "grade6", torques 100 300 600, no [dynamics]
    assert choose_errors(case, None) == ("grade6", "[ltca] errors")
    assert choose_errors(case, None, sweep=True) == ("grade6", "[ltca] errors")
    assert choose_torques(case, "grade6", None) == ((100.0, 300.0, 600.0), "[ltca] torques_Nm")
    assert choose_speeds(case, None) == ((1000.0, 10000.0, 25.0), "the default grid")
    assert choose_torques(case, "grade6", [50.0]) == ((50.0,), "given")


def test_the_paper_case_names_its_figures_operating_points():
    case = load_case("yuan2018")
    assert choose_errors(case, None) == ("long", "[dynamics] errors")
    assert choose_torques(case, "long", None)[0] == (300.0, 2500.0)
    assert choose_errors(case, None, sweep=True) == ("short", "[dynamics] sweep_errors")
    assert choose_torques(case, "short", None, sweep=True)[0] == (100.0, 300.0, 500.0, 1000.0, 1500.0, 2000.0,
                                                                  2500.0)
    assert choose_speeds(case, None)[0] == (1000.0, 10000.0, 25.0)


def _raw(**dynamics):
    import tomllib
    from importlib import resources
    raw = tomllib.loads(resources.files("helixdyn.cases").joinpath("example.toml").read_text(encoding="utf-8"))
    raw["dynamics"] = dynamics
    return raw


@pytest.mark.parametrize("dynamics, field, words", [
    ({"errors": "shrot"}, "dynamics.errors", "grade6"),
    ({"sweep_speed_rpm": [1000, 2000]}, "dynamics.sweep_speed_rpm", "[start, stop, step]"),
    ({"sweep_speed_rpm": [3000, 2000, 10]}, "dynamics.sweep_speed_rpm", "stop must be >= start"),
    ({"torques_Nm": [-5]}, "dynamics.torques_Nm", "> 0"),
    ({"speeds": 3}, "dynamics", "speeds"),
])
def test_a_bad_dynamics_table_is_named(dynamics, field, words):
    with pytest.raises(InputError) as err:
        parse_case(_raw(**dynamics), "x.toml")
    assert str(err.value).startswith(f"{field}") and words in str(err.value), str(err.value)


def test_sweep_and_dynamics_of_a_new_users_case_run_with_its_defaults_and_say_so(tmp_path, capsys, monkeypatch):
    """``helixdyn init && helixdyn sweep my_case.toml`` (issue: exit 2, the paper's `short` set was the default)."""
    monkeypatch.chdir(tmp_path)
    assert main(["init"]) == 0
    capsys.readouterr()
    assert main(["sweep", "my_case.toml", "--estimate"]) == 0
    out = capsys.readouterr().out
    assert ("helixdyn sweep: from the case: errors grade6 ([ltca] errors), torques 100 300 600 N m ([ltca] "
            "torques_Nm), speeds 1000..10000 r/min (361 points) (the default grid)") in out
    assert main(["dynamics", "my_case.toml", "--estimate"]) == 0
    assert "errors grade6 ([ltca] errors), torques 100 300 600 N m" in capsys.readouterr().out
    assert main(["sweep", "my_case.toml", "--errors", "grade6", "--torque", "300", "--speed-rpm", "2000:3000:500",
                 "--estimate"]) == 0
    assert "from the case" not in capsys.readouterr().out  # every value given: nothing to say
    assert main(["sweep", "my_case.toml", "--errors", "short", "--estimate"]) == 2
    assert "--errors" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["ltca", "dynamics", "sweep", "static", "modes", "tolerance", "study"])
def test_the_automotive_case_runs_every_command_with_its_own_defaults(command, capsys):
    """The second built-in example (z 31/67, grade 6 on both gears, a hunting cycle) through every command with
    its own defaults: each resolves them from the case and prints its estimate (the runs themselves: minutes)."""
    assert main([command, "automotive", "--estimate"]) == 0
    out = capsys.readouterr().out
    assert "estimate: ~" in out
    if command in ("dynamics", "sweep", "study"):
        assert "from the case:" in out and "[dynamics]" in out


def test_the_automotive_case_iso_table(capsys):
    assert main(["iso", "automotive"]) == 0
    out = capsys.readouterr().out
    assert "single_pitch_um" in out and "ISO 1328-1:1995 grade 6" in out
