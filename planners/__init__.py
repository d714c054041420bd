"""Policies for the redarm env: harmony search, the paper's baselines, OMPL, SB3."""
