"""Re-encode GDAL's S-57 test cell 1B5X02NE.000 from GDAL's own dump of it.

GDAL publishes the cell in ``autotest/ogr/data/s57/1B5X02NE.000`` together with
``1B5X02NE.000.xml``, the output of its ``8211dump -xml_all_details`` (every field
definition and every subfield value of every record). The binary could not be brought
onto the build machine, the dump could; this script writes the cell back from the
values of that dump as an ISO/IEC 8211 file (leader, directory, field area; ``b1n``
little-endian integers, ``A`` strings ended by a unit terminator, ``A(n)`` / ``R(n)``
fixed-width text, ``B(40)`` 5 raw bytes). Each record's data size is checked against
the ``dataSize`` the dump gives, and the whole file against the 9362 bytes GDAL's
file has. The one value the dump gives only as a number is ``STED`` (``R(4)``,
3.0), written as ``03.0``.

Run from the repository root: ``python tests/data/s57/reencode_1B5X02NE.py``.
"""

from __future__ import annotations

import struct
from pathlib import Path

UT, FT = b"\x1f", b"\x1e"

# tag: (structure code, type code, escape, name, array descriptor, format controls)
FIELDS = {
    "0000": (
        "0",
        "0",
        "   ",
        "",
        "0001DSIDDSIDDSSI0001DSPM0001VRIDVRIDATTVVRIDVRPCVRIDVRPTVRID"
        "SGCCVRIDSG2DVRIDSG3D0001FRIDFRIDFOIDFRIDATTFFRIDNATFFRIDFFPCFRIDFFPTFRIDFSPC"
        "FRIDFSPT",
        "",
    ),
    "0001": ("0", "5", "   ", "ISO/IEC 8211 Record Identifier", "", "(b12)"),
    "DSID": (
        "1",
        "6",
        "   ",
        "Data set identification field",
        "RCNM!RCID!EXPP!INTU!DSNM!EDTN!UPDN!UADT!ISDT!STED!PRSP!PSDN!PRED!PROF!AGEN!COMT",
        "(b11,b14,2b11,3A,2A(8),R(4),b11,2A,b11,b12,A)",
    ),
    "DSSI": (
        "1",
        "6",
        "   ",
        "Data set structure information field",
        "DSTR!AALL!NALL!NOMR!NOCR!NOGR!NOLR!NOIN!NOCN!NOED!NOFA",
        "(3b11,8b14)",
    ),
    "DSPM": (
        "1",
        "6",
        "   ",
        "Data set parameter field",
        "RCNM!RCID!HDAT!VDAT!SDAT!CSCL!DUNI!HUNI!PUNI!COUN!COMF!SOMF!COMT",
        "(b11,b14,3b11,b14,4b11,2b14,A)",
    ),
    "VRID": (
        "1",
        "6",
        "   ",
        "Vector record identifier field",
        "RCNM!RCID!RVER!RUIN",
        "(b11,b14,b12,b11)",
    ),
    "ATTV": ("2", "6", "   ", "Vector record attribute field", "*ATTL!ATVL", "(b12,A)"),
    "VRPC": (
        "1",
        "6",
        "   ",
        "Vector record pointer control field",
        "*VPUI!VPIX!NVPT",
        "(b11,2b12)",
    ),
    "VRPT": (
        "2",
        "6",
        "   ",
        "Vector record pointer field",
        "*NAME!ORNT!USAG!TOPI!MASK",
        "(B(40),4b11)",
    ),
    "SGCC": ("1", "6", "   ", "Coordinate control field", "CCUI!CCIX!CCNC", "(b11,2b12)"),
    "SG2D": ("2", "5", "   ", "2-D Coordinate field", "*YCOO!XCOO", "(2b24)"),
    "SG3D": ("2", "5", "   ", "3-D Coordinate (sounding array) field", "*YCOO!XCOO!VE3D", "(3b24)"),
    "FRID": (
        "1",
        "6",
        "   ",
        "Feature record identifier field",
        "RCNM!RCID!PRIM!GRUP!OBJL!RVER!RUIN",
        "(b11,b14,2b11,2b12,b11)",
    ),
    "FOID": ("1", "6", "   ", "Feature object identifier field", "AGEN!FIDN!FIDS", "(b12,b14,b12)"),
    "ATTF": ("2", "6", "-A ", "Feature record attribute field", "*ATTL!ATVL", "(b12,A)"),
    "NATF": ("2", "6", "-A ", "Feature record national attribute field", "*ATTL!ATVL", "(b12,A)"),
    "FFPC": (
        "1",
        "6",
        "   ",
        "Feature record to feature object pointer control field",
        "FFUI!FFIX!NFPT",
        "(b11,2b12)",
    ),
    "FFPT": (
        "2",
        "6",
        "   ",
        "Feature record to feature object pointer field",
        "*LNAM!RIND!COMT",
        "(B(64),b11,A)",
    ),
    "FSPC": (
        "1",
        "6",
        "   ",
        "Feature record to spatial record pointer control field",
        "FSUI!FSIX!NSPT",
        "(b11,2b12)",
    ),
    "FSPT": (
        "2",
        "6",
        "   ",
        "Feature record to spatial record pointer field",
        "*NAME!ORNT!USAG!MASK",
        "(B(40),3b11)",
    ),
}
FORMATS = {  # the subfield formats, expanded from the format controls above
    "DSID": "b11 b14 b11 b11 A A A A8 A8 R4 b11 A A b11 b12 A",
    "DSSI": "b11 b11 b11 b14 b14 b14 b14 b14 b14 b14 b14",
    "DSPM": "b11 b14 b11 b11 b11 b14 b11 b11 b11 b11 b14 b14 A",
    "VRID": "b11 b14 b12 b11",
    "ATTV": "b12 A",
    "VRPT": "B40 b11 b11 b11 b11",
    "SG2D": "b24 b24",
    "SG3D": "b24 b24 b24",
    "FRID": "b11 b14 b11 b11 b12 b12 b11",
    "FOID": "b12 b14 b12",
    "ATTF": "b12 A",
    "FSPT": "B40 b11 b11 b11",
}
PACK = {"b11": "<B", "b12": "<H", "b14": "<I", "b24": "<i"}


def encode(tag: str, values: list) -> bytes:
    fmts = FORMATS[tag].split()
    out = b""
    for k, value in enumerate(values):
        fmt = fmts[k % len(fmts)]
        if fmt in PACK:
            out += struct.pack(PACK[fmt], value)
        elif fmt == "A":
            out += value.encode("latin-1") + UT
        elif fmt == "B40":
            out += bytes.fromhex(value)
        else:  # A8, R4: fixed width
            width = int(fmt[1:])
            assert len(value) == width, (tag, value)
            out += value.encode("ascii")
    return out + FT


def digits(n: int) -> int:
    return max(1, len(str(n)))


def record(leader_id: str, fields: list[tuple[str, bytes]], ddr: bool = False) -> bytes:
    lengths = [len(data) for _, data in fields]
    positions = [sum(lengths[:k]) for k in range(len(fields))]
    if ddr:
        size_len, size_pos = 3, 4
    else:
        size_len, size_pos = digits(max(lengths)), digits(max(positions))
    directory = (
        b"".join(
            tag.encode() + f"{n:0{size_len}d}".encode() + f"{p:0{size_pos}d}".encode()
            for (tag, _), n, p in zip(fields, lengths, positions, strict=True)
        )
        + FT
    )
    base = 24 + len(directory)
    total = base + sum(lengths)
    if ddr:
        leader = f"{total:05d}3LE1 09{base:05d} ! {size_len}{size_pos}04"
    else:
        leader = f"{total:05d} D     {base:05d}   {size_len}{size_pos}04"
    assert len(leader) == 24
    return leader.encode() + directory + b"".join(data for _, data in fields)


def ddr() -> bytes:
    fields = []
    for tag, (struct_code, type_code, esc, name, array, fmt) in FIELDS.items():
        controls = f"{struct_code}{type_code}00;&{esc}"
        text = (controls + name).encode() + UT + array.encode()
        # the file control field ends after its list of tag pairs (no format controls)
        text += FT if tag == "0000" else UT + fmt.encode() + FT
        fields.append((tag, text))
    return record("L", fields, ddr=True)


A1 = [402, "1"]  # the ATTV (attribute 402, value "1") many edges and nodes carry


def vrpt(*pairs: tuple[str, int]) -> list:
    out: list = []
    for name, topi in pairs:
        out += [name + "000000", 255, 255, topi, 255]
    return out


def fspt(*items: tuple[str, int, int]) -> list:
    out: list = []
    for name, ornt, usag in items:
        out += [name + "000000", ornt, usag, 255]
    return out


def pts(*coords: int) -> list:
    return list(coords)


AREA13 = [
    (n, 2, 3)
    for n in (
        "8210",
        "8211",
        "8212",
        "8204",
        "8207",
        "820F",
        "8209",
        "820D",
        "820A",
        "820E",
        "8208",
        "8213",
        "8214",
    )
]

# (expected data size, [(tag, values)]) for records 1.. in file order
RECORDS = [
    (
        119,
        [
            (
                "DSID",
                [
                    10,
                    1,
                    1,
                    5,
                    "1B5X02NE.000",
                    "1",
                    "0",
                    "19980223",
                    "19980223",
                    "03.0",
                    1,
                    "",
                    "1.0",
                    1,
                    65535,
                    "",
                ],
            ),
            ("DSSI", [2, 1, 1, 3, 0, 18, 0, 3, 19, 25, 0]),
        ],
    ),
    (44, [("DSPM", [20, 1, 2, 17, 23, 20000, 1, 1, 1, 1, 500000, 10, ""])]),
    (
        86,
        [
            ("VRID", [110, 2, 1, 1]),
            (
                "SG3D",
                pts(
                    -16247245,
                    30490822,
                    34,
                    -16248212,
                    30490672,
                    14,
                    -16247437,
                    30489071,
                    -32,
                    -16247598,
                    30490356,
                    12,
                ),
            ),
        ],
    ),
    (
        122,
        [
            ("VRID", [110, 3, 1, 1]),
            (
                "SG3D",
                pts(
                    -16248237,
                    30489386,
                    -23,
                    -16248604,
                    30491133,
                    14,
                    -16248648,
                    30490435,
                    -2,
                    -16246891,
                    30488663,
                    -42,
                    -16247084,
                    30490149,
                    6,
                    -16248776,
                    30489696,
                    -21,
                    -16248237,
                    30489386,
                    -23,
                ),
            ),
        ],
    ),
    (43, [("VRID", [110, 1, 1, 1]), ("SG2D", pts(-16247747, 30491172))]),
]
# isolated and connected nodes: (RCID, carries ATTV, y, x)
NODES = [
    (2, True, -16247213, 30488417),
    (6, True, -16246750, 30489508),
    (5, True, -16249333, 30491076),
    (3, True, -16249333, 30489713),
    (1, True, -16247387, 30488712),
    (17, False, -16249250, 30489152),
    (18, False, -16248199, 30488728),
    (19, False, -16247090, 30488987),
    (7, True, -16249010, 30491061),
    (4, True, -16249140, 30491137),
    (8, True, -16246750, 30489737),
    (9, True, -16246750, 30490149),
    (10, True, -16246750, 30490734),
    (11, True, -16247385, 30491583),
    (12, True, -16248779, 30491583),
    (13, False, -16248810, 30488417),
    (14, False, -16247670, 30488417),
    (15, False, -16247349, 30488417),
    (16, False, -16249333, 30489345),
]
for rcid, attv, y, x in NODES:
    fields = [("VRID", [120, rcid, 1, 1])] + ([("ATTV", A1)] if attv else [])
    RECORDS.append((55 if attv else 43, [*fields, ("SG2D", [y, x])]))
# edges: (size, RCID, carries ATTV, start node, end node, coordinates)
EDGES = [
    (
        105,
        25,
        False,
        "7810",
        "780F",
        pts(
            -16249038,
            30489031,
            -16248835,
            30488831,
            -16248276,
            30488761,
            -16247820,
            30488870,
            -16247378,
            30488511,
        ),
    ),
    (
        267,
        23,
        True,
        "7804",
        "7806",
        pts(
            -16249064,
            30491012,
            -16249163,
            30490846,
            -16249145,
            30490706,
            -16249064,
            30490557,
            -16249001,
            30490327,
            -16248843,
            30490268,
            -16248487,
            30489998,
            -16248361,
            30489998,
            -16248158,
            30489838,
            -16248122,
            30489599,
            -16247978,
            30489480,
            -16247838,
            30489479,
            -16247820,
            30489670,
            -16247738,
            30489650,
            -16247684,
            30489498,
            -16247490,
            30489450,
            -16247378,
            30489530,
            -16247346,
            30489744,
            -16247269,
            30489724,
            -16247220,
            30489538,
            -16247116,
            30489628,
            -16246999,
            30489418,
            -16246832,
            30489438,
        ),
    ),
    (69, 3, True, "7805", "7804", []),
    (
        166,
        2,
        True,
        "7801",
        "7803",
        pts(
            -16247520,
            30488874,
            -16247736,
            30488958,
            -16247909,
            30488965,
            -16248089,
            30488972,
            -16248238,
            30489022,
            -16248519,
            30489001,
            -16248633,
            30489001,
            -16248747,
            30489029,
            -16248866,
            30489064,
            -16248974,
            30489135,
            -16249243,
            30489551,
        ),
    ),
    (86, 1, True, "7802", "7801", pts(-16247269, 30488591)),
    (86, 4, True, "7806", "7802", pts(-16246750, 30488417)),
    (73, 21, False, "7811", "780D", pts(-16249022, 30488661)),
    (81, 22, False, "7812", "780E", pts(-16248018, 30488672, -16247825, 30488557)),
    (73, 14, False, "7805", "780C", pts(-16249333, 30491583)),
    (56, 24, False, "7801", "7813", []),
    (56, 5, False, "7804", "7807", []),
    (
        118,
        6,
        True,
        "7807",
        "7808",
        pts(
            -16248807,
            30490893,
            -16248220,
            30490293,
            -16247801,
            30490060,
            -16247090,
            30489975,
            -16246892,
            30489862,
        ),
    ),
    (
        118,
        11,
        True,
        "780C",
        "7809",
        pts(
            -16248609,
            30491359,
            -16247813,
            30490850,
            -16247251,
            30490547,
            -16247042,
            30490441,
            -16246910,
            30490328,
        ),
    ),
    (
        102,
        12,
        True,
        "780A",
        "780B",
        pts(-16246861, 30490813, -16247108, 30491113, -16247334, 30491470),
    ),
    (73, 13, False, "780B", "780A", pts(-16246750, 30491583)),
    (56, 16, False, "780E", "780D", []),
    (56, 17, False, "780F", "780E", []),
    (56, 18, False, "7802", "780F", []),
    (56, 7, False, "7808", "7806", []),
    (56, 15, False, "7809", "7808", []),
    (56, 9, False, "780A", "7809", []),
    (56, 10, False, "780C", "780B", []),
    (69, 8, True, "7803", "7805", []),
    (56, 19, False, "7810", "7803", []),
    (73, 20, False, "780D", "7810", pts(-16249333, 30488417)),
]
for size, rcid, attv, start, end, coords in EDGES:
    fields = [("VRID", [130, rcid, 1, 1])] + ([("ATTV", A1)] if attv else [])
    fields.append(("VRPT", vrpt((start, 1), (end, 2))))
    RECORDS.append((size, fields + ([("SG2D", coords)] if coords else [])))
# features: (size, RCID, PRIM, GRUP, OBJL, FIDN, FIDS, ATTF values, FSPT items)
FEATURES = [
    (181, 13, 3, 2, 302, 2135888865, 723, [18, "1"], AREA13),
    (183, 14, 3, 2, 306, 2135889056, 723, [109, "", 117, ""], AREA13),
    (180, 15, 3, 2, 308, 2135889254, 723, [72, ""], AREA13),
    (80, 20, 1, 2, 129, 2134681620, 368, [125, "1"], [("6E02", 255, 255)]),
    (88, 21, 1, 2, 129, 2134681605, 368, [125, "1", 133, "40000"], [("6E03", 255, 255)]),
    (75, 1, 2, 2, 30, 2135887792, 723, [], [("8201", 1, 255), ("8202", 1, 255)]),
    (
        141,
        2,
        3,
        1,
        42,
        2135887941,
        723,
        [87, "-5", 88, "0"],
        [
            ("8208", 2, 3),
            ("8202", 2, 1),
            ("8201", 2, 1),
            ("8204", 2, 3),
            ("8207", 2, 3),
            ("8206", 2, 1),
            ("8205", 2, 1),
            ("8203", 2, 1),
        ],
    ),
    (
        108,
        3,
        3,
        1,
        42,
        2135887744,
        723,
        [87, "2", 88, "5"],
        [("820A", 2, 3), ("820B", 1, 1), ("8209", 2, 3), ("820C", 1, 1)],
    ),
    (93, 4, 3, 1, 42, 2135887662, 723, [87, "5", 88, "10"], [("820D", 2, 3), ("820C", 2, 1)]),
    (
        124,
        5,
        3,
        1,
        42,
        2135887595,
        723,
        [87, "0", 88, "2"],
        [
            ("820E", 2, 3),
            ("8203", 1, 1),
            ("8205", 1, 1),
            ("8206", 1, 1),
            ("820F", 2, 3),
            ("820B", 2, 1),
        ],
    ),
    (80, 6, 2, 2, 43, 2135888102, 723, [174, "0"], [("8206", 2, 255)]),
    (80, 7, 2, 2, 43, 2135888059, 723, [174, "0"], [("8203", 2, 255)]),
    (80, 8, 2, 2, 43, 2135888025, 723, [174, "2"], [("820B", 2, 255)]),
    (80, 9, 2, 2, 43, 2135887981, 723, [174, "5"], [("820C", 1, 255)]),
    (
        115,
        10,
        3,
        1,
        71,
        2135888213,
        723,
        [],
        [
            ("8201", 1, 1),
            ("8202", 1, 1),
            ("8213", 2, 3),
            ("8214", 2, 3),
            ("8210", 2, 3),
            ("8211", 2, 3),
            ("8212", 2, 3),
        ],
    ),
    (81, 11, 2, 2, 72, 2135888277, 723, [90, "30"], [("8215", 1, 255)]),
    (81, 12, 2, 2, 72, 2135888244, 723, [90, "20"], [("8216", 1, 255)]),
    (80, 16, 1, 2, 121, 2135888456, 723, [113, "9"], [("6E01", 255, 255)]),
    (
        124,
        17,
        3,
        2,
        121,
        2135888439,
        723,
        [113, "9", 187, "4"],
        [
            ("8208", 2, 3),
            ("8202", 2, 1),
            ("8201", 2, 1),
            ("8204", 2, 3),
            ("8217", 2, 1),
            ("8203", 2, 1),
        ],
    ),
    (84, 18, 2, 2, 122, 2135888485, 723, [60, "4", 187, "2"], [("8218", 1, 255)]),
    (80, 19, 2, 2, 126, 2135888529, 723, [64, "6"], [("8219", 1, 255)]),
]
for size, rcid, prim, grup, objl, fidn, fids, attf, items in FEATURES:
    fields = [("FRID", [100, rcid, prim, grup, objl, 1, 1]), ("FOID", [65535, fidn, fids])]
    fields += [("ATTF", attf)] if attf else []
    RECORDS.append((size, [*fields, ("FSPT", fspt(*items))]))


def main() -> None:
    out = ddr()
    for number, (size, fields) in enumerate(RECORDS, start=1):
        encoded = [("0001", struct.pack("<H", number) + FT)]
        encoded += [(tag, encode(tag, values)) for tag, values in fields]
        rec = record("D", encoded)
        assert len(rec) - 24 == size, (number, len(rec) - 24, size)
        out += rec
    path = Path(__file__).with_name("1B5X02NE.000")
    path.write_bytes(out)
    print(f"{path}: {len(out)} bytes, {len(RECORDS)} records (GDAL's file: 9362 bytes)")


if __name__ == "__main__":
    main()
