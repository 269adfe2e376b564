"""Load: what a sweep, a report or the paper holds, read and checked into typed records and data frames
(run directories, episodes.csv files, TensorBoard scalars, the paper's printed values). Nothing here
computes a cell or renders a table.
"""
