"""A ratings file as spreadsheets write it reads as the plain CSV does; what cannot be read is explained."""

from __future__ import annotations

import pytest

from sculptor.analysis.ratings import RatingsError, read_ratings

PLAIN = "time,rating,x,y\n31.2,1,6,8\n33.9,3,6.5,8\n"


def _samples(path):
    return [(s.time, s.rating, s.visitor) for s in read_ratings(path)]


@pytest.mark.parametrize("data", [
    pytest.param("\ufeffTime,Rating,X,Y\r\n31.2,1,6,8\r\n33.9,3,6.5,8\r\n".encode(), id="excel-csv-utf-8"),
    pytest.param(b"time;rating;x;y\n31.2;1;6;8\n33.9;3;6.5;8\n", id="semicolons"),
    pytest.param(b"time\trating\tx\ty\n31.2\t1\t6\t8\n33.9\t3\t6.5\t8\n", id="tabs"),
    pytest.param(b"time,rating,x,y\r31.2,1,6,8\r33.9,3,6.5,8\r", id="old-mac-line-ends"),
])
def test_a_spreadsheets_ratings_file_reads_as_the_plain_one(tmp_path, data):
    plain, other = tmp_path / "plain.csv", tmp_path / "other.csv"
    plain.write_text(PLAIN)
    other.write_bytes(data)
    assert _samples(other) == _samples(plain) == [(31.2, 1.0, (6.0, 8.0)), (33.9, 3.0, (6.5, 8.0))]


@pytest.mark.parametrize("data, message", [
    pytest.param("time,rating,note\n31.2,1,fine\n33.9,3,très bien\n".encode("latin-1"),
                 ":3: the ratings file is not UTF-8 text; save it as CSV UTF-8", id="latin-1"),
    pytest.param("time,rating,note\r31.2,1,fine\r33.9,3,très bien\r".encode("latin-1"),
                 ":3: the ratings file is not UTF-8 text", id="latin-1-old-mac-line-ends"),
    pytest.param(b"time;rating\n31,2;1\n", ":2: expected numbers in time, rating; got 31,2, 1; write decimals"
                 " with a point", id="decimal-comma"),
])
def test_what_a_ratings_file_cannot_say_is_explained_with_its_line(tmp_path, data, message):
    path = tmp_path / "r.csv"
    path.write_bytes(data)
    with pytest.raises(RatingsError) as err:
        read_ratings(path)
    assert str(err.value).startswith(f"{path}{message}")
