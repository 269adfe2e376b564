"""Compute: pure functions from loaded episodes to the numbers a report shows (table cells with their
intervals, per-seed gait match and named gaits, the quality targets' checks, CoT-speed curves, their
minima and crossovers). No file is read or written here.
"""
