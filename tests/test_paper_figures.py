"""The paper's figures in truck_env/data/paper_figures.json are complete and self-consistent.

The inconsistency list is checked against recomputation, so a misprint in the paper is recorded
once, in the data, and a transcription error in the data makes a test fail.
"""

from __future__ import annotations

import itertools
import json
import statistics
from importlib import resources

import pytest

from truck_env import paper

FIGS = paper.load_paper_figures()
CASES = list(itertools.product(paper.MANEUVERS, paper.SPEEDS_KMH, paper.RESPONSES))


def test_rms_rows_cover_every_case_and_response_once() -> None:
    keys = [(r.maneuver, r.speed_kmh, r.response) for r in FIGS.rms]
    assert len(keys) == 24
    assert sorted(keys) == sorted(CASES)
    assert len({r.cite for r in FIGS.rms}) == 24


def test_rms_rows_sit_in_the_right_tables() -> None:
    for r in FIGS.rms:
        tractor = r.response.startswith("tractor")
        expected = {("dlc", True): 2, ("ssc", True): 3, ("dlc", False): 4, ("ssc", False): 5}
        assert r.table == expected[(r.maneuver, tractor)], r.cite
        assert r.cite.startswith(f"Table {r.table}, row ") and f"{r.speed_kmh} km/h" in r.cite


def test_percent_difference_is_relative_to_the_reference() -> None:
    assert paper.percent_difference(0.196, 0.203) == pytest.approx(3.44828, abs=1e-5)
    assert paper.percent_difference(0.203, 0.196) == pytest.approx(3.57143, abs=1e-5)
    assert paper.percent_difference(-1.0, -2.0) == pytest.approx(50.0)
    with pytest.raises(ValueError):
        paper.percent_difference(1.0, 0.0)


def test_percent_interval_by_hand() -> None:
    # 0.196 vs 0.203 at 3 decimals: |diff| in [0.006, 0.008], reference in [0.2025, 0.2035].
    lo, hi = paper.percent_difference_interval(0.196, 0.203, 0.0005)
    assert lo == pytest.approx(100 * 0.006 / 0.2025)
    assert hi == pytest.approx(100 * 0.008 / 0.2035)
    assert paper.percent_difference_interval(1.0, 1.0005, 0.0005)[0] == 0.0


def test_printed_percentages_follow_from_rms_except_listed_rows() -> None:
    inconsistent = {r.cite for r in FIGS.rms if not r.percent_consistent()}
    listed = {ref for i in FIGS.inconsistencies if i.kind == "percent_mismatch" for ref in i.refs}
    assert inconsistent == listed
    # The mismatches found when the data were written: Table 2/3 yaw rows and all hitch Fz rows.
    assert len(listed) == 6
    assert all(
        paper.rms(m, s, "hitch_fz_n").cite in listed for m in paper.MANEUVERS for s in (60, 90)
    )


def test_text_vs_table_3473_vs_3743_is_recorded() -> None:
    row = paper.rms("dlc", 60, "tractor_ay_g")
    assert row.percent_difference == 3.473
    hits = [i for i in FIGS.inconsistencies if i.kind == "text_vs_table" and row.cite in i.refs]
    assert len(hits) == 1
    assert "3.473" in hits[0].what and "3.743" in hits[0].what
    # Rounding of 0.196/0.203 admits both readings, which is why the row is not a percent_mismatch.
    lo, hi = paper.percent_difference_interval(row.proposed, row.trucksim, row.half_ulp)
    assert lo < 3.473 < hi and lo < 3.743 < hi


def test_averages_mismatches_are_listed_exactly() -> None:
    scopes = {"dlc": ["dlc"], "ssc": ["ssc"], "all": ["dlc", "ssc"]}
    flagged = {ref for i in FIGS.inconsistencies if i.kind == "average_mismatch" for ref in i.refs}
    assert {a.scope for a in FIGS.averages} == set(scopes)
    for a in FIGS.averages:
        mean = statistics.mean(
            r.percent_difference for r in FIGS.rms if r.maneuver in scopes[a.scope]
        )
        # Each quantity is printed to 3 decimals: allow one half-ulp for each.
        assert (abs(mean - a.value) > 0.001) == (a.scope in flagged), a
    assert flagged == {"dlc", "ssc"}


def test_kingpin_load_arithmetic() -> None:
    m2, g, d, e = 28730.0, 9.81, 5.5, 5.24
    static = m2 * g * e / (d + e)
    assert static == pytest.approx(137509, abs=1)
    fz_rms = [paper.rms(m, s, "hitch_fz_n") for m in paper.MANEUVERS for s in paper.SPEEDS_KMH]
    ratios = [static / v for r in fz_rms for v in (r.proposed, r.trucksim)]
    assert all(5.09 < x < 5.12 for x in ratios)
    (rec,) = [i for i in FIGS.inconsistencies if i.kind == "parameter_vs_figure"]
    assert "137509" in rec.what and "5.1" in rec.what


def test_spot_values() -> None:
    assert paper.rms("dlc", 60, "hitch_fz_n").trucksim == 26986.385
    assert paper.rms("dlc", 60, "hitch_fz_n").table == 4
    assert paper.rms("ssc", 90, "tractor_yaw_rate_degps").proposed == 7.874
    assert paper.rms("ssc", 60, "hitch_fy_n").percent_difference == 3.155
    (p,) = paper.peaks("dlc", 90, "tractor_ay_g")
    assert (p.value, p.unit, p.time_s, p.time_range_s) == (0.489, "g", None, (3.788, 6.854))
    (p,) = paper.peaks("dlc", 60, "hitch_fy_n")
    assert (p.value, p.source_model) == (10407.8, "proposed")
    (p,) = paper.peaks("ssc", 90, "trailer_yaw_rate_degps")
    assert (p.value, p.time_range_s) == (9.518, (2.5, 3.0))
    assert {(o.speed_kmh, o.time_s) for o in FIGS.onsets} == {(60, 1.997), (90, 1.689)}
    assert "Zubir" in FIGS.source.citation and len(FIGS.source.authors) == 4


def test_one_peak_per_case_and_response_and_above_rms() -> None:
    keys = [(p.maneuver, p.speed_kmh, p.response) for p in FIGS.peaks]
    assert sorted(keys) == sorted(CASES)
    for p in FIGS.peaks:
        r = paper.rms(p.maneuver, p.speed_kmh, p.response)
        # An RMS can never exceed the signal's peak magnitude, whichever model the peak is from.
        assert p.value >= max(r.proposed, r.trucksim), p
        assert p.time_s is None or p.time_range_s is None
        assert p.source_model == "unstated" or p.source_model in p.quote
        assert p.source_model != "unstated" or p.note


def test_peak_filters() -> None:
    assert len(paper.peaks()) == 24
    assert len(paper.peaks("ssc")) == 12
    assert len(paper.peaks(speed_kmh=60)) == 12
    assert len(paper.peaks(response="hitch_fz_n")) == 4


@pytest.mark.parametrize(
    ("args", "call"),
    [
        (("lane_change", 60, "tractor_ay_g"), paper.rms),
        (("dlc", 70, "tractor_ay_g"), paper.rms),
        (("dlc", 60, "roll_rate"), paper.rms),
        (("SSC",), paper.peaks),
        ((None, 80), paper.peaks),
        ((None, None, "hitch_fx_n"), paper.peaks),
    ],
)
def test_unknown_keys_raise_key_error(args: tuple, call) -> None:
    with pytest.raises(KeyError, match="unknown"):
        call(*args)


def test_json_records_have_the_documented_fields() -> None:
    raw = json.loads(
        resources.files("truck_env.data").joinpath("paper_figures.json").read_text("utf-8")
    )
    rms_fields = {
        "table",
        "maneuver",
        "speed_kmh",
        "response",
        "proposed",
        "trucksim",
        "percent_difference",
        "decimals",
        "cite",
        "note",
    }
    assert all(set(r) == rms_fields for r in raw["rms"])
    assert all({"where", "what", "detail"} <= set(i) for i in raw["inconsistencies"])
    assert all(p["quote"] and p["cite"] for p in raw["peaks"] + raw["onsets"] + raw["averages"])
