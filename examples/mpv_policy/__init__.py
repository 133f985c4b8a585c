"""The paper's pipeline end to end on CPU: synthetic driving scenes, monocular estimates, the Monocular
Plan View built with planview, and the two-branch driving policy's
ablation (python -m examples.mpv_policy)."""
