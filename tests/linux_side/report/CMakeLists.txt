# Tests of linux_side/report: statistics against a hand-made trace, file format, export, plots.
reflex_test(NAME report_test SOURCES report_test.cpp LIBS reflex_report LABELS unit TIMEOUT 60)
