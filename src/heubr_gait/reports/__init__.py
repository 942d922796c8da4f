"""Every report and figure writer, above the stages whose results they write.

compare-gaits' report.json, report.md and time series (``compare``), envelope.md (``envelope``,
``envelope_cost``), robots.md (``robots``), simulation.md (``simulation``), the figures and the offline
meshcat page.
"""
