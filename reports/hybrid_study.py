"""The coupled burrower's archived stability and step-convergence study (validation/reference-data/hybrid/
study.json, written by ``python -m validation study hybrid``) as the report's HTML tables.  It lays out what
the study computed (validation.records.hybrid_archive.study_tables, which the README's block shows too) and
computes nothing.
"""
from __future__ import annotations

import html

from validation.records.hybrid_archive import load_study as load
from validation.records.hybrid_archive import study_status as status
from validation.records.hybrid_archive import study_tables

__all__ = ["html_tables", "load"]


def html_tables(study: dict) -> str:
    """The report's tables, with the study's freshness (its provenance hash against today's code: a stale
    study is shown, flagged, never silently reused; the README's copy carries no freshness, so that it does
    not change when code does)."""
    t = study_tables(study)
    fresh = status(study) == "fresh"
    flag = ("<p>Fresh: the study's provenance hash matches today's decks, master, FMU sources and study code.</p>"
            if fresh else
            "<p class='fail'>STALE: the decks, the coupling master, the FMU's sources or the study's code changed "
            "since this study ran (its provenance hash differs); its figures are of the older code. Rerun: "
            "make hybrid-study.</p>")

    def tab(head, rows):
        h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
        return f"<table><tr>{h}</tr>{body}</table>"
    return ("<h4>Stability and step convergence (archived: validation/reference-data/hybrid/study.json)</h4>"
            "<p>FMU alone, both pairs RFT:</p>" + tab(t["fmu_head"], t["fmu"])
            + "<p>Coupled runs:</p>" + tab(t["dem_head"], t["dem"]) + f"<p>{html.escape(t['summary'])}</p>" + flag)
