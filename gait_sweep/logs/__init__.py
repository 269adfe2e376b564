"""The logs a run writes besides TensorBoard: MCAP files (their writer, the per-step log and the 3D scene
in Foxglove's published schemas) and the Foxglove layout that views them.
"""
