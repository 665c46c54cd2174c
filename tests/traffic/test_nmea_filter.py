"""Single-part sentences of message types usvplan does not read are dropped before
pyais parses them: the reports and static data are exactly those of the full path."""

from __future__ import annotations

import pytest
from pyais import encode_dict
from pyais.util import compute_checksum

from usvplan.traffic import nmea
from usvplan.traffic.nmea import read_nmea_reports

SAMPLES = ["gatehouse.nmea", "mixed.txt", "nmea_data_sample.txt", "sample.ais", "timestamped.ais"]
READ = nmea._POSITION_TYPES | nmea._STATIC_TYPES


def _both(path):
    """(filtered, unfiltered) results as reprs (NaN compares equal) and the count dropped."""
    dropped, unwanted = [], nmea._unwanted

    def counting(sentence):
        dropped.append(unwanted(sentence))
        return dropped[-1]

    with pytest.MonkeyPatch.context() as m:
        m.setattr(nmea, "_unwanted", counting)
        filtered = read_nmea_reports(path)
        m.setattr(nmea, "_unwanted", lambda sentence: False)
        unfiltered = read_nmea_reports(path)
    return repr(filtered), repr(unfiltered), sum(dropped)


@pytest.mark.parametrize("name", SAMPLES)
def test_recorded_logs_give_the_reports_of_the_unfiltered_path(shared_data, name):
    filtered, unfiltered, _ = _both(shared_data / "ais" / "pyais_samples" / name)
    assert filtered == unfiltered


def _sentence(kind, mmsi=211_000_001, **fields):
    return encode_dict({"msg_type": kind, "mmsi": mmsi, **fields}, sentence_type="VDM")


@pytest.mark.parametrize("kind", range(1, 28))
def test_the_first_payload_character_is_the_message_type(kind):
    try:
        sentences = _sentence(kind)
    except Exception:  # a type pyais cannot encode from these fields alone
        pytest.skip(f"pyais encodes no type {kind} from an mmsi")
    first = sentences[0].encode("ascii")  # the reader judges the line's bytes
    payload = first.split(b",")[5]
    assert payload[:1] == nmea._armored(kind)
    assert nmea._unwanted(first) is (len(sentences) == 1 and kind not in READ)
    assert nmea._unwanted(b"\\c:1700000000*55\\" + first) is nmea._unwanted(first)


def test_a_synthetic_mixed_log_gives_the_same_reports(tmp_path):
    at = {"lat": 54.0, "lon": 10.0}
    lines = []
    for k in range(40):
        t = 1_700_000_000 + k
        for kind in (1, 4, 21, 27, 8, 18, 24):
            extra = {**at, "speed": 5.0, "course": 45.0} if kind in (1, 18) else {}
            extra = {**at} if kind in (21, 27) else extra
            for s in _sentence(kind, 211_000_000 + k % 3, **extra):
                lines.append(f"{t}.0 {s}")
        # a two-part static report with an unread single part between its parts
        first, second = _sentence(5, 211_000_000 + k % 3, shipname="A", to_bow=9, to_stern=3)
        lines += [first, _sentence(4)[0], second]
        # a Gatehouse wrapper before an unread sentence: it stays with that one
        wrapper = f"$PGHP,1,2023,11,14,22,13,{k % 60},0,338,2,,1,09"
        lines += [f"{wrapper}*{compute_checksum(wrapper):02X}", _sentence(4)[0]]
        lines.append(f"{t}.5 {_sentence(1, 366_000_000, **at, speed=1.0, course=0.0)[0]}")
    path = tmp_path / "mixed.nmea"
    path.write_text("\n".join(lines) + "\n")
    filtered, unfiltered, dropped = _both(path)
    assert filtered == unfiltered
    wrapped = read_nmea_reports(path)[0][-1]  # a wrapper's time went to its type 4, not here
    assert (wrapped.mmsi, wrapped.time) == (366_000_000, 1_700_000_039.5)
    assert dropped > 100  # the filter did drop sentences here
