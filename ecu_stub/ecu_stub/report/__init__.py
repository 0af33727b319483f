"""A run for people: the deadline summary (summary) and report.html (page)."""
