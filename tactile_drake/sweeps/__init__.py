"""`tactile-drake sweep` and `sweep-report`: a sweep file's expansion into runs, where they
execute, their output folder, the results table and the report.

It may import `runs` and every layer below it.
"""
