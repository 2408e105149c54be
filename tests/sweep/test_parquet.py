"""points.parquet, read with pyarrow, equals points.csv cell for cell.

Runs a small real sweep with the release binary (GAITOPT_BIN or
target/release/gaitopt) into a temporary directory.
"""

import csv
import math
import os
import pathlib
import subprocess

import pyarrow as pa
import pyarrow.parquet as pq

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("GAITOPT_BIN", str(ROOT / "target" / "release" / "gaitopt"))


def run_sweep(out):
    subprocess.run(
        [BIN, "sweep", "--out", str(out),
         "--grid", "speed=[0.3,2.0]", "--grid", "stride_length=0.8:1.6:2",
         "--intervals", "20", "--starts", "1", "--quiet"],
        check=True,
    )


def test_parquet_equals_csv(tmp_path):
    run_sweep(tmp_path)
    table = pq.read_table(tmp_path / "points.parquet")
    with open(tmp_path / "points.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert table.column_names == header
    assert table.num_rows == len(body) == 2 * 2 * 3
    schema = table.schema
    assert schema.field("speed").type == pa.float64()
    assert schema.field("winner").type == pa.bool_()
    assert schema.field("iterations").type == pa.uint64()
    cols = table.to_pydict()
    for i, line in enumerate(body):
        for name, text in zip(header, line):
            value = cols[name][i]
            if text == "":
                assert value is None, (name, i, value)
            elif pa.types.is_floating(schema.field(name).type):
                assert value == float(text) or (math.isnan(value) and math.isnan(float(text))), (name, i)
            elif pa.types.is_boolean(schema.field(name).type):
                assert value == (text == "true"), (name, i)
            elif pa.types.is_integer(schema.field(name).type):
                assert value == int(text), (name, i)
            else:
                assert value == text, (name, i)
    # one winner per point; walking at the slow corner, running at the fast one
    winners = {}
    for i in range(table.num_rows):
        if cols["winner"][i]:
            key = (cols["speed"][i], cols["stride_length"][i])
            assert key not in winners
            winners[key] = cols["gait_class"][i]
    assert len(winners) == 4
    assert winners[(0.3, 0.8)] == "walk"
    assert winners[(2.0, 0.8)] == "run"
