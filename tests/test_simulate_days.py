from conftest import snapshot


def test_protocol_contract_and_stm_days(run):
    out = run.json("simulate-days", "--days", "15", "--stm-every", "5", "--stm-days", "5", "--preset", "paper-7", "--seed", "4")
    days = out["days"]
    assert [d["day"] for d in days] == list(range(1, 16))
    assert [d["day"] for d in days if d["reason"] == "least-eaten"] == [5, 10, 15]
    assert all(d["reason"] == "requested" for d in days if d["day"] % 5)
    assert len(out["summary"]) == 7
    assert sum(r["chosen"] for r in out["summary"].values()) == 15
    assert sum(r["by_stm"] for r in out["summary"].values()) == 3


def test_stm_days_pick_a_least_eaten_option(run):
    out = run.json("simulate-days", "--days", "30", "--stm-every", "3", "--stm-days", "5", "--seed", "2")
    days, names = out["days"], list(out["summary"])
    for i, d in enumerate(days):
        if d["reason"] != "least-eaten":
            continue
        window = [x["breakfast"] for x in days[max(0, i - 5) : i]]
        assert window.count(d["breakfast"]) == min(window.count(n) for n in names)


def test_same_seed_same_days(run):
    a = run.json("simulate-days", "--seed", "11")
    assert a == run.json("simulate-days", "--seed", "11")
    assert a != run.json("simulate-days", "--seed", "12")


def test_uses_a_temporary_store_unless_home_given(run, no_home, tmp_path):
    assert run.json("simulate-days")["store"] == {"mode": "temporary", "home": None}
    assert not no_home.exists()  # the platform's store is not where the protocol runs
    h = tmp_path / "kept"
    run("--home", h, "simulate-days", "--days", "4", "--preset", "paper-7", "--in-place")
    assert len(run.json("--home", h, "stm", "show")["window"]) == 4
    run("--home", h, "simulate-days", "--days", "2", "--in-place")  # memory as it is
    assert run.json("--home", h, "stm", "show")["next_day"] == 7


def test_table_for_people(run):
    out = run("simulate-days").stdout
    assert "times chosen by STM" in out and "honey-milk" in out


def test_breakfast_home_stands_in_for_home(run, taught, tmp_path, monkeypatch):
    """$BREAKFAST_HOME names the store as --home does: a copy of it, --in-place, the mix refused."""
    run("serve", "fruit-plate")
    before = snapshot(taught)
    doc = run.json("simulate-days", "--days", "6")
    assert doc["store"] == {"mode": "copy", "home": str(taught)} == run.json("--home", taught, "simulate-days",
                                                                              "--days", "6")["store"]
    assert doc["days"][0]["day"] == 2 and snapshot(taught) == before  # the store's log continued, on a copy
    assert "$BREAKFAST_HOME" in run("simulate-days", "--preset", "large-20", code=2).stderr
    assert snapshot(taught) == before
    run("simulate-days", "--days", "3", "--in-place")
    assert run.json("stm", "show")["next_day"] == 5
    # a store that holds no breakfasts yet: the protocol's paper-7, in the copy only
    fresh = tmp_path / "fresh"
    monkeypatch.setenv("BREAKFAST_HOME", str(fresh))
    doc = run.json("simulate-days", "--days", "3")
    assert doc["store"] == {"mode": "copy", "home": str(fresh)} and len(doc["summary"]) == 7
    assert not fresh.exists()
