"""The MDP's pure terms: functions of batched signals with no state and no simulator, so each can be tested
on hand-made arrays: the reward terms of eq. 4-15, the aborts (terminations), the energy and Cost of
Transport definitions, the footfall classifier and the geometry they share.
"""
