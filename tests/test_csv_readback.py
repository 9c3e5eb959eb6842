"""The read-back check itself fails on the CSV an LTI sweep used to write (an unquoted header
``A[0,0],...``: every reader sees more header fields than row fields) and passes on its fix."""

import pytest

from tests.csv_readback import assert_reads_back


def test_the_check_catches_an_unquoted_header_and_passes_the_quoted_one(tmp_path):
    bad, good = tmp_path / "bad.csv", tmp_path / "good.csv"
    bad.write_text("scheme,A[0,1],stable\ndob_adrc,1.0,true\n")
    good.write_text('scheme,"A[0,1]",stable\ndob_adrc,1.0,true\n')
    with pytest.raises(AssertionError):
        assert_reads_back(bad)
    assert assert_reads_back(good) == [{"scheme": "dob_adrc", "A[0,1]": "1.0", "stable": "true"}]
