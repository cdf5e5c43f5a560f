"""The claims table: every claim of the reference beside the exact number."""

from __future__ import annotations

from suspension_ctrl.report.document import Report


def section_claims(rep: Report) -> None:
    """The table of claims."""
    rep.add("## Claims of the reference beside the exact numbers\n")
    lines = [
        "| section | claim | reference | exact (this project) | verdict |",
        "|---|---|---|---|---|",
    ]
    for c in rep.claims:
        lines.append(f"| {c.section} | {c.claim} | {c.reference} | {c.exact} | {c.verdict} |")
    rep.add("\n".join(lines))
