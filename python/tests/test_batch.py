"""herd.batch: the lines of `herd batch`, locally, by shards and on a dask.distributed LocalCluster."""
import json

import numpy as np
import pytest

import herd
from conftest import ROOT, cli

TABLE1 = str(ROOT / "data" / "experiments" / "table1.json")
SWEEP = {"herd.noise.motion": [1.866, 3.732]}


def keyed(rows):
    return {(json.dumps(r["parameters"], sort_keys=True), r["trial"]): r for r in rows}


@pytest.fixture(scope="module")
def table1():
    s = herd.Scenario.from_file(TABLE1).with_values({"simulation.duration": 200.0})
    return s, herd.batch(s, 3, SWEEP, jobs=2)


def test_rows_are_the_cli_lines(table1, tmp_path):
    s, b = table1
    path = tmp_path / "s.json"
    path.write_text(json.dumps(s.to_dict()))
    out = tmp_path / "r.jsonl"
    cli("batch", path, "--trials", 3, "--sweep", "herd.noise.motion=1.866,3.732", "--jobs", 2, "-q", "-o", out)
    lines = [json.loads(l) for l in out.read_text().splitlines()]
    header, trials = lines[0], lines[1:]
    assert header["schema"] == "herd.batch/1" and b.header["fingerprint"] == header["fingerprint"]
    assert len(b) == 6 and keyed(b.rows) == keyed(trials)


def test_rows_are_in_task_order_and_columns_are_arrays(table1):
    _, b = table1
    assert [(r["parameters"]["herd.noise.motion"], r["trial"]) for r in b.rows] == \
        [(v, i) for v in SWEEP["herd.noise.motion"] for i in range(3)]
    c = b.columns
    assert c["herd.noise.motion"].dtype == np.float64 and c["trial"].dtype == np.int64
    assert c["status"].dtype.kind == "U" and c["final_offset_distance"].shape == (6,)
    assert list(c["seed"]) == [herd.trial_seed(1001, i) for i in range(3)] * 2
    rates = b.success_rate("herd.noise.motion")
    for v in SWEEP["herd.noise.motion"]:
        sel = c["herd.noise.motion"] == v
        assert rates[v] == np.mean(c["status"][sel] == "reached_goal")


def test_shards_and_sweep_strings_give_the_same_rows(table1):
    s, b = table1
    parts = [herd.batch(s, 3, ["herd.noise.motion=1.866,3.732"], jobs=1, shard=(i, 2)).rows for i in range(2)]
    assert len(parts[0]) == 3 and keyed(parts[0] + parts[1]) == keyed(b.rows)
    # String sweeps are ordered by their parsed values (9 before 10), not as text.
    rows = herd.batch(s.with_values({"simulation.duration": 1.0}), 1, ["herders.count=9,10,7"], jobs=2).rows
    assert [r["parameters"]["herders.count"] for r in rows] == [9, 10, 7]


def test_dask_local_cluster_gives_the_local_rows(table1):
    distributed = pytest.importorskip("distributed")
    s, b = table1
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = herd.batch(s, 3, SWEEP, client=client).rows
    assert rows == b.rows


def test_summarize_equals_herd_summarize(table1, tmp_path):
    _, b = table1
    out = tmp_path / "r.jsonl"
    out.write_text("\n".join(json.dumps(x) for x in [b.header] + b.rows) + "\n")
    for success in ("held", "reached", "within:1.0"):
        theirs = json.loads(cli("summarize", out, "--format", "json", "--success", success))
        ours = b.summarize(success=success)
        assert len(ours) == len(theirs["groups"]) == 2
        for row, g in zip(ours, theirs["groups"]):
            assert row["herd.noise.motion"] == g["parameters"]["herd.noise.motion"]
            assert row["n"] == g["n"] and row["successes"] == g["successes"]
            flat = {}

            def walk(prefix, d):
                for k, v in d.items():
                    if isinstance(v, dict):
                        walk(f"{prefix}{k}.", v)
                    else:
                        flat[prefix + k] = v
            walk("", {k: v for k, v in g.items() if k != "parameters"})
            for k, v in flat.items():
                if isinstance(v, list):
                    assert [row[f"{k}_lo"], row[f"{k}_hi"]] == v, k
                else:
                    assert row[k] == v, k
    with pytest.raises(herd.InputError) as e:
        b.summarize(by="nope")
    assert e.value.key == "by"


def test_summary_wilson_interval_is_the_formula(table1):
    _, b = table1
    z = 1.959963984540054
    for row in b.summarize():
        n, k = row["n"], row["successes"]
        p = k / n
        centre, half = p + z * z / (2 * n), z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        lo, hi = (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)
        assert row["wilson95_lo"] == pytest.approx(lo, abs=1e-12) and row["wilson95_hi"] == pytest.approx(hi, abs=1e-12)


def test_to_pandas(table1):
    pd = pytest.importorskip("pandas")
    _, b = table1
    df = b.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == len(b)
    for k, v in b.columns.items():
        assert np.array_equal(df[k].to_numpy(), v) or (v.dtype.kind == "f" and np.allclose(df[k], v, equal_nan=True))
    s = b.to_pandas(summary=True)
    assert len(s) == 2 and "herd.noise.motion" in s.columns and list(s["n"]) == [3, 3]
