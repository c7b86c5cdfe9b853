"""What every task's diagram is built and run with: the typed scenario's common part (each
task's own section is its spec type in `tasks/`), the stations (the plant with its sensors,
drives, observers and loggers, for the elastic arm and for the WAM), the simulation, the start
checks, the scores' truth-side helpers and Meshcat.

It may import `base`, `world`, `arms`, `hardware` and `perception`; not `control`, which
stands beside it (each task puts its controllers into a station).
"""
