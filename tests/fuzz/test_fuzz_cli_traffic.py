"""Hostile AIS CSV files and ``traffic`` options, run in process with every promise checked."""

from __future__ import annotations

from _promises import run_in_process
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import number_text

FUZZ = settings(
    max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

COLUMNS = ("MMSI", "BaseDateTime", "LAT", "LON", "SOG", "COG", "Heading", "VesselName",
           "Length", "Width", "")  # fmt: skip
GOOD_ROW = {"MMSI": "1", "BaseDateTime": "2022-01-03T00:00:00", "LAT": "40.0", "LON": "-74.0",
            "SOG": "5.0", "COG": "90.0", "Heading": "90", "VesselName": "A", "Length": "20",
            "Width": "5", "": ""}  # fmt: skip
TIMES = st.one_of(
    st.sampled_from(
        [
            "2022-01-03T00:00:00",
            "9999-12-31T23:59:59-23:59",
            "0001-01-01T00:00+23:59",
            "2022-13-01T00:00:00",
            "",
            "now",
            "2022-01-03T00:00:00Z",
        ]
    ),
    st.datetimes().map(lambda t: t.isoformat()),
)


@FUZZ
@given(
    header=st.lists(st.sampled_from(COLUMNS), min_size=1, max_size=12),
    rows=st.lists(
        st.dictionaries(st.sampled_from(COLUMNS), st.one_of(number_text(), TIMES), max_size=4),
        min_size=0,
        max_size=4,
    ),
)
def test_ais_csv_columns_and_values(inputs, capsys, header, rows):
    """Any header (a column twice, one missing) and any values (inf, 10^400, dates)."""
    folder = inputs / "ais"
    folder.mkdir(exist_ok=True)
    lines = [",".join(header)]
    for changes in rows:
        row = {**GOOD_ROW, **changes}
        lines.append(",".join(row[c].replace(",", ";").replace("\n", " ") for c in header))
    (folder / "a.csv").write_text("\n".join(lines) + "\n")
    status, _, err = run_in_process(
        ["traffic", folder / "a.csv", "--origin", "40,-74", "--out", folder / "o.yaml"],
        capsys,
        folder,
        ["o.yaml"],
        kind="ais csv",
    )
    if len(set(header)) < len(header):
        assert status == 2 and "given more than once" in err, err
    (folder / "o.yaml").unlink(missing_ok=True)


@FUZZ
@given(
    option=st.sampled_from(["--origin", "--min-speed", "--margin", "--start"]),
    value=st.one_of(number_text(), st.tuples(number_text(), number_text()).map(",".join), TIMES),
)
def test_traffic_options(inputs, capsys, option, value):
    """``--origin 95,0``, ``--margin inf``, ``--start 9999-12-31T23:59-23:59``: file or 1 line."""
    argv = ["traffic", inputs / "ok.csv", "--out", inputs / "o.yaml"]
    if option != "--origin":
        argv += ["--origin", "40,-74"]
    run_in_process([*argv, f"{option}={value}"], capsys, inputs, ["o.yaml"], kind="traffic options")
    (inputs / "o.yaml").unlink(missing_ok=True)
