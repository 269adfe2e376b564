"""The studies' Hydra configs (experiments that pin a recipe, and their budgets), kept off the user's
config groups; a study run puts them on the search path with hydra.searchpath=[pkg://studies.conf]."""
