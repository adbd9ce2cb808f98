"""The hyperparameters of `train_dvn` come from the game, however it is given: a dict naming
the `large` preset gets thesis table 3.3, and the run's `config.toml` says which and why."""

import re
from pathlib import Path

import pongsearch


def _config(run: str) -> str:
    return (Path(run) / "config.toml").read_text()


def _value(text: str, key: str) -> str:
    m = re.search(rf"^{key} = (.+)$", text, re.MULTILINE)
    assert m, f"{key} missing from\n{text}"
    return m.group(1)


def test_a_dict_of_the_large_preset_gets_table_3_3(tmp_path):
    tiny = dict(episodes=1, batch=32, replay=500, eval_episodes=1, eval_hit_cap=5)
    run = pongsearch.train_dvn({"preset": "large"}, tmp_path / "large", **tiny)
    text = _config(run)
    assert float(_value(text, "lr")) == 1e-4
    assert _value(text, "target_sync") == "8"
    assert float(_value(text, "eps_start")) == 0.8
    assert _value(text, "hyperparameters_from").startswith('"large preset (thesis table 3.3)')

    run = pongsearch.train_dvn({"preset": "large", "width": 1200}, tmp_path / "wider", **tiny)
    text = _config(run)
    assert float(_value(text, "lr")) == 1e-3
    assert _value(text, "target_sync") == "100"
    assert _value(text, "hyperparameters_from").startswith('"default')
